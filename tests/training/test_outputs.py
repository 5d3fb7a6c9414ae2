"""What the training commands write, and where (without the RL extra)."""

from __future__ import annotations

from pathlib import Path

from training import measure, ppo, rllib_ppo

ROOT = Path(__file__).resolve().parents[2]


def test_a_fresh_ppo_run_never_writes_over_a_checkpoint(tmp_path, capsys):
    shipped = ROOT / "training" / "checkpoints" / "ppo_pot"
    before = {p.name: p.read_bytes() for p in shipped.iterdir() if p.is_file()}
    assert ppo.main(["--steps", "1", "--out", str(shipped)]) == 2
    err = capsys.readouterr().err
    assert "already holds a run" in err and "--resume" in err  # it ships its config.json
    assert {p.name: p.read_bytes() for p in shipped.iterdir() if p.is_file()} == before


def test_training_commands_default_to_the_ignored_runs_folder(capsys):
    ignored = (ROOT / ".gitignore").read_text().split()
    assert "/runs/" in ignored
    for module in (ppo, measure):
        try:
            module.main(["--help"] if module is ppo else ["x", "--help"])
        except SystemExit:
            pass
        text = " ".join(capsys.readouterr().out.split())
        assert "(default runs/" in text, module.__name__


def test_the_speed_benchmark_defaults_to_runs_and_its_recorded_table_has_every_player():
    import subprocess
    import sys

    text = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "agent_speed.py"), "--help"],
                          capture_output=True, text=True, check=True).stdout
    assert "(default runs/agent_speed.md" in " ".join(text.split())
    table = (ROOT / "benchmarks" / "results" / "agent_speed.md").read_text()
    for name in ("new", "basic_pro", "basic"):  # the rows docs/agents.md quotes
        assert f"\n| {name} | " in table, name


def test_the_rllib_command_reads_the_games_options_and_refuses_a_bad_one_first(capsys):
    assert rllib_ppo.main(["--noise", "nan", "--rules", "standard"]) == 2  # before Ray is needed
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [err] and "noise: nan" in err


def test_measure_refuses_a_bad_player_or_games_in_one_line_before_writing(tmp_path, capsys):

    cases = [(["no_such_module:Player"], "cannot load player"),
             (["random", "--games", "6"], "games: a match is a positive multiple of 4"),
             (["random", "--shots", "0"], "--shots: at least 1")]
    for argv, message in cases:
        out = tmp_path / "m"
        assert measure.main([*argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.splitlines() == [err] and message in err, err
        assert not out.exists()
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "player.json").write_text('{"player": "learned"}')  # a checkpoint without its weights
    assert measure.main([str(broken), "--out", str(tmp_path / "m")]) == 2
    assert "broken checkpoint" in capsys.readouterr().err and not (tmp_path / "m").exists()
