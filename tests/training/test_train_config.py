"""The one configuration of a training run: the same type and defaults for both
commands, every field on the command line, the run folder's stored configuration, the
TensorBoard log and the curves over seeds (no RL extra needed)."""

from __future__ import annotations

import argparse
import json

import attrs
import pytest

from training import config as cfg
from training import ppo, selfplay
from training.config import TrainConfig
from training.eventlog import EventLog, crc32c, read_scalars
from training.seeds import parse_seeds, plot_seeds


def _parser(command):
    p = argparse.ArgumentParser()
    cfg.add_arguments(p, command)
    return p


def test_both_commands_share_the_defaults_and_have_every_field_they_read_on_the_command_line(capsys):
    for command in cfg.COMMANDS:
        assert cfg.from_arguments(_parser(command).parse_args([])) == TrainConfig()  # no default of its own
    fields = {f.name: f for f in attrs.fields(TrainConfig)}
    assert (TrainConfig().rollouts, TrainConfig().mini_batches, TrainConfig().entropy) == (128, 4, 0.01)
    for module, command in ((ppo, cfg.PPO), (selfplay, cfg.SELFPLAY)):
        with pytest.raises(SystemExit):
            module.main(["--help"])
        text = " ".join(capsys.readouterr().out.split())
        for name, f in fields.items():
            flag = "--" + name.replace("_", "-")
            if command in f.metadata["commands"]:
                assert flag in text and " ".join(f.metadata["help"].split()) in text, (command, name)
            else:
                assert f"{flag} " not in text, (command, name)
    given = cfg.from_arguments(_parser(cfg.SELFPLAY).parse_args(
        ["--hidden", "8", "8", "--learning-rate", "0.01", "--anchors", "random", "basic", "--league-layout",
         '{"cue": [0.5, 0.5], "8": [0.5, 1.5]}', "--rules", "standard"]))
    assert given == attrs.evolve(TrainConfig(), hidden=(8, 8), learning_rate=0.01, anchors=("random", "basic"),
                                 league_layout={"cue": [0.5, 0.5], "8": [0.5, 1.5]}, rules="standard")
    assert TrainConfig.from_dict(given.to_dict()) == given  # what config.json holds comes back
    gates = {("--gate", "none"): None, ("--gate=-50,50",): (-50.0, 50.0), (): (0.0, 100.0)}
    for argv, gate in gates.items():
        config = cfg.from_arguments(_parser(cfg.SELFPLAY).parse_args(list(argv)))
        assert config.gate == gate and TrainConfig.from_dict(config.to_dict()) == config
    assert TrainConfig(steps=8000, stage=2000).generations == 4 and TrainConfig(steps=10, stage=4).generations == 3


@pytest.mark.parametrize("bad, field", [({"games": 6}, "games"), ({"rollouts": 0}, "rollouts"),
                                        ({"rules": "snooker"}, "rules"), ({"hidden": ()}, "hidden"),
                                        ({"noise_ramp": 2.0}, "noise_ramp"), ({"league_layout": [1]}, "league_layout"),
                                        ({"gate": (100, 0)}, "gate"), ({"gate": "0,x"}, "gate"),
                                        ({"gate_alpha": 0.5}, "gate"), ({"gate_games": 10}, "gate_games")])
def test_a_bad_value_is_one_line_naming_the_field(bad, field):
    with pytest.raises(ValueError, match=f"^{field}: "):
        TrainConfig(**bad)
    with pytest.raises(ValueError, match="unknown configuration keys"):
        TrainConfig.from_dict({"rollout": 3})


def test_the_run_s_game_is_the_base_layers_game_config():
    from pool_marl.config import GameConfig

    config = TrainConfig(noise=0.5, rules="standard", league_layout={"cue": [0.5, 0.5], "8": [0.5, 1.5]})
    assert config.game == GameConfig(noise=0.5, rules="standard")
    assert config.league_game == GameConfig(noise=0.5, rules="standard", layout={"cue": (0.5, 0.5), "8": (0.5, 1.5)})


@pytest.mark.parametrize("bad, message", [
    ({"noise": -1.0}, "^noise: -1.0 is not a scale"),  # the game's own reader of noise
    ({"noise": float("nan")}, "^noise: nan"),
    ({"league_layout": {"cue": [9.0, 9.0]}}, "^layout"),  # off the table: the game's layout check
])
def test_the_game_s_own_checks_refuse_a_bad_configuration(bad, message):
    with pytest.raises(ValueError, match=message):
        TrainConfig(**bad)


@pytest.mark.parametrize("text, message", [("[" * 100_000, "nested too deep"), ("{", "not a JSON layout"),
                                           ("[1, 2]", "expected a JSON object")])
def test_a_bad_league_layout_is_a_usage_error_not_a_traceback(text, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        selfplay.main(["--league-layout", text, "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert e.value.code == 2 and message in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("module", [ppo, selfplay])
@pytest.mark.parametrize("argv, message", [(["--games", "6"], "games: league games per pair"),
                                           (["--seeds", "0,x"], "--seeds: expected comma-separated"),
                                           (["--resume"], "no run to resume")])
def test_the_commands_refuse_bad_configurations_with_rc_2(module, argv, message, tmp_path, capsys):
    if module is ppo and argv[0] == "--games":
        argv = ["--rollouts", "0"]
        message = "rollouts: expected a positive number"
    assert module.main([*argv, "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [err] and message in err
    assert not (tmp_path / "run").exists()


def test_a_run_folder_is_refused_when_used_and_resumed_only_with_its_own_configuration(tmp_path):
    config = TrainConfig(steps=100, stage=50)
    cfg.prepare_run(tmp_path, config, resume=False)
    assert cfg.stored(tmp_path) == config
    with pytest.raises(ValueError, match="already holds a run: --resume continues it"):
        cfg.check_run(tmp_path, config, resume=False)
    with pytest.raises(ValueError, match=r"other settings \(entropy, rollouts\)"):
        cfg.check_run(tmp_path, attrs.evolve(config, rollouts=64, entropy=0.0), resume=True)
    cfg.prepare_run(tmp_path, attrs.evolve(config, steps=200), resume=True)  # made longer
    assert cfg.stored(tmp_path).steps == 200
    with pytest.raises(ValueError, match="already holds a checkpoint"):
        cfg.check_run(tmp_path / "other", config, resume=False, used=True)
    args = _parser(cfg.PPO).parse_args(["--steps", "300"])
    args.resume = True
    assert cfg.resumed(args, tmp_path) == attrs.evolve(config, steps=300)  # the stored run, longer


def test_the_run_log_is_tensorboard_s_event_format(tmp_path):
    assert crc32c(b"123456789") == 0xE3069283  # the CRC-32C check value
    log = EventLog(tmp_path)
    log.scalars(10, {"train/potted_rate": 0.25, "ppo/Loss/Policy loss": -1.5})
    log.scalars(20, {"train/potted_rate": 0.5})
    assert log.path.parent == tmp_path / "tb" and log.path.name.startswith("events.out.tfevents.")
    assert read_scalars(log.path) == [(10, "train/potted_rate", 0.25), (10, "ppo/Loss/Policy loss", -1.5),
                                      (20, "train/potted_rate", 0.5)]
    assert EventLog(tmp_path).path != log.path  # a resumed run writes a file of its own
    data = bytearray(log.path.read_bytes())
    data[-6] ^= 0xFF
    log.path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="damaged record"):
        read_scalars(log.path)


def test_tensorboard_reads_the_log_when_installed(tmp_path):
    accumulator = pytest.importorskip("tensorboard.backend.event_processing.event_accumulator")
    EventLog(tmp_path).scalars(7, {"train/won_rate": 0.75})
    ea = accumulator.EventAccumulator(str(tmp_path / "tb"))
    ea.Reload()
    assert [(e.step, e.value) for e in ea.Scalars("train/won_rate")] == [(7, 0.75)]


def test_seed_curves_have_a_band_from_the_lowest_to_the_highest_seed(tmp_path):
    assert parse_seeds("0,1,2") == (0, 1, 2) and parse_seeds(None) == ()
    for bad in ("1,1", "-1", "a"):
        with pytest.raises(ValueError, match="--seeds"):
            parse_seeds(bad)
    folders = []
    for k, won in enumerate(([0, 0, 1, 1], [0, 1, 1, 1], [1, 1, 1, 1])):
        folder = tmp_path / f"seed_{k}"
        folder.mkdir()
        ppo.write_curve([(10 * (i + 1), 0.0, w, 1.0) for i, w in enumerate(won)], folder / "curve.csv", "won")
        folders.append(folder)
    path = plot_seeds(folders, tmp_path / "curves.png", "won", ylabel="won (%)", title="t", bins=2)
    assert path.stat().st_size > 0
    rows = [list(map(float, r.split(","))) for r in (tmp_path / "curves.csv").read_text().splitlines()[1:]]
    assert rows[0] == [20, pytest.approx(0.5), 0.0, 1.0, 0.0, 0.5, 1.0]  # steps 10-20
    assert rows[1] == [40, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]  # steps 30-40
    json.dumps(rows)
