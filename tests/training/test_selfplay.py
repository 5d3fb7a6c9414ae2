"""The self-play toolkit without the RL extra: opponent sampling, the growing league,
checkpoints as plug-in players, and the loop driven by a small numpy learner."""

import json
from pathlib import Path

import attrs
import numpy as np
import pytest

import agents
from agents.random_agent import RandomAgent
import evaluation
from pool_marl.config import GameConfig
from pool_marl.curriculum import RandomLayout
from pool_marl.wrappers import LearnerView, SingleAgentEnv
from training import selfplay
from training.learned import LearnedPlayer, load_layers, save_checkpoint
from training.config import TrainConfig
from training.eventlog import read_scalars
from training.selfplay import OpponentPool, run

VIEW = LearnerView("canonical", "discrete")


def random_layers(seed, hidden=16):
    rng = np.random.default_rng(seed)
    k = VIEW.candidates.n
    return [(rng.normal(size=(52, hidden)), rng.normal(size=hidden)), (rng.normal(size=(hidden, k)), np.zeros(k))]


class NumpyLearner:
    """A learner for the loop's test: each generation perturbs its weights (no RL)."""

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)
        self.layers = random_layers(seed)
        self.steps = 0

    def learn(self, steps):
        self.layers = [(w + 0.1 * self.rng.normal(size=w.shape), b) for w, b in self.layers]
        self.steps += steps

    def episodes(self):
        """A game every 5 steps, won on even ones (what the loop's curve and log read)."""
        return [(s, 0.0, float(s % 10 == 0), 1.0) for s in range(5, self.steps + 1, 5)]

    def save(self, path, settings):
        return save_checkpoint(path, self.layers, VIEW, {"steps_trained": self.steps, **settings})

    def restore(self, path):
        self.layers = [(w.astype(float), b.astype(float)) for w, b in load_layers(path)]
        self.steps = json.loads((Path(path) / "settings.json").read_text())["steps_trained"]
        self.restored = Path(path).name


class StopAt(NumpyLearner):
    """Ctrl-C while training generation ``stop``."""

    def __init__(self, seed, stop):
        super().__init__(seed)
        self.stop, self.calls = stop, 0

    def learn(self, steps):
        self.calls += 1
        if self.calls == self.stop:
            raise KeyboardInterrupt
        super().learn(steps)


def test_sampling_latest_uniform_and_prioritised():
    pool = OpponentPool("pfsp", seed=0)
    for name in ("a", "b", "c"):
        pool.add(name, agents.make("random", seed=0))
    assert np.allclose(pool.probabilities(), 1 / 3)  # equal priors
    pool.current = 2
    for _ in range(6):
        pool.record(0.0)  # the learner keeps losing to c
    pool.current = 0
    for _ in range(6):
        pool.record(1.0)  # and beats a
    p = pool.probabilities()
    assert p[2] > p[1] > p[0]
    draws = [(pool.reset(seed=k), pool.current)[1] for k in range(200)]
    assert draws.count(2) > draws.count(0)
    latest = OpponentPool("latest", seed=0)
    latest.add("a", None)
    latest.add("b", None)
    assert list(latest.probabilities()) == [0.0, 1.0]
    best = OpponentPool("best", seed=0)
    for name in ("a", "b", "c"):
        best.add(name, None)
    assert list(best.probabilities()) == [1.0, 0.0, 0.0]  # the first until a gate says otherwise
    best.set_best("b")
    assert list(best.probabilities()) == [0.0, 1.0, 0.0]
    with pytest.raises(ValueError, match="sampling"):
        OpponentPool("strongest")


def test_checkpoint_loads_as_a_player_and_plays_legal_candidates(tmp_path):
    path = save_checkpoint(tmp_path / "ck", random_layers(1), VIEW, {"seed": 1})
    player = agents.make(str(path), seed=0)
    assert isinstance(player, LearnedPlayer) and player.name == "ck"
    env = SingleAgentEnv(player, seat=0, layouts=RandomLayout(n=3), noise=False)
    obs, _ = env.reset(seed=4)
    action = player.act(obs)
    actions, mask = VIEW.candidates.shots(env.game.table_state, env.game.rules)
    legal = [i for i in np.flatnonzero(mask) if np.allclose(actions[i], action)]
    assert legal, "the player's shot is one of the legal candidates"
    assert np.array_equal(player.act(obs), action)  # greedy: deterministic
    with pytest.raises(ValueError, match="player.json"):
        (tmp_path / "bad").mkdir()
        (tmp_path / "bad" / "player.json").write_text("{}")
        agents.make(str(tmp_path / "bad"))


SMALL = {"cue": [0.5, 0.5], "1": [0.5, 1.2], "9": [0.3, 1.6], "8": [0.7, 1.6]}


def test_checkpoint_plays_a_match_by_its_path(tmp_path):
    path = save_checkpoint(tmp_path / "ck", random_layers(2), VIEW, {})
    m = evaluation.play_match(str(path), "random", games=4, seed=3, settings=evaluation.GameSettings(GameConfig(layout=SMALL)),
                              runner=evaluation.Runner(workers=1))
    assert len(m.records) == 4 and not any(r.forfeit for r in m.records)


def test_loop_grows_the_league_and_writes_ratings(tmp_path):
    settings = TrainConfig(steps=20, stage=10, sampling="uniform", games=4, balls=1, seed=5, league_layout=SMALL,
                           gate=None)
    pool = OpponentPool(settings.sampling, seed=0)
    lines = []
    history = run(settings, NumpyLearner(0), pool, tmp_path, runner=evaluation.Runner(backend="serial"),
                  echo=lines.append)
    assert pool.labels == ["random", "gen_001", "gen_002"]
    league = evaluation.load_league(tmp_path / "league")
    assert [p.label for p in league.config.players] == pool.labels
    assert sorted(len(m.records) for m in league.matches.values()) == [4, 4, 4]
    assert {h.generation for h in history} == {1, 2}
    assert json.loads((tmp_path / "ratings.json").read_text())[-1]["generation"] == 2
    assert (tmp_path / "ratings.png").stat().st_size > 0
    ck = json.loads((tmp_path / "gen_002" / "settings.json").read_text())
    assert ck["selfplay"]["seed"] == 5 and ck["generation"] == 2
    assert json.loads((tmp_path / "gen_002" / "ratings.json").read_text())[0]["label"] == "gen_002"
    assert "generation 2" in lines[-1] and "| gen_002 |" in lines[-1]
    agents.make(str(tmp_path / "gen_001"))
    assert [r.split(",")[0] for r in (tmp_path / "curve.csv").read_text().splitlines()] == \
        ["step", "5", "10", "15", "20"]
    logged = read_scalars(next((tmp_path / "tb").iterdir()))
    assert [s for s, tag, _ in logged if tag == "league/gen_002"] == [20]
    assert [(s, v) for s, tag, v in logged if tag == "train/won_rate"] == [(10, 0.5), (20, 0.5)]
    assert json.loads((tmp_path / "config.json").read_text()) == settings.to_dict()


def test_a_rerun_never_overwrites_and_resume_goes_on_after_the_last_finished_generation(tmp_path):
    settings = TrainConfig(steps=20, stage=10, sampling="pfsp", games=4, balls=1, seed=5, league_layout=SMALL,
                           gate=None)
    serial = evaluation.Runner(backend="serial")
    with pytest.raises(KeyboardInterrupt):
        run(settings, StopAt(0, stop=2), OpponentPool("pfsp", seed=0), tmp_path, runner=serial, echo=lambda _: None)
    assert selfplay.finished_generations(tmp_path) == 1 and not (tmp_path / "gen_002").exists()
    weights = (tmp_path / "gen_001" / "weights.npz").read_bytes()
    with pytest.raises(ValueError, match="already holds a run"):
        run(settings, NumpyLearner(0), OpponentPool("pfsp", seed=0), tmp_path, runner=serial, echo=lambda _: None)
    other = attrs.evolve(settings, stage=11)
    with pytest.raises(ValueError, match="other settings .*stage"):
        run(other, NumpyLearner(0), OpponentPool("pfsp", seed=0), tmp_path, runner=serial, echo=lambda _: None,
            resume=True)
    learner, pool, lines = NumpyLearner(1), OpponentPool("pfsp", seed=0), []
    history = run(settings, learner, pool, tmp_path, runner=serial, echo=lines.append, resume=True)
    assert learner.restored == "gen_001" and learner.steps == 20  # 10 from gen_001, 10 more
    assert (tmp_path / "gen_001" / "weights.npz").read_bytes() == weights
    assert pool.labels == ["random", "gen_001", "gen_002"] and pool.games[1] == 2.0
    assert lines[0] == "resuming after generation 1 of 2"
    assert {h.generation for h in history} == {1, 2}
    league = evaluation.load_league(tmp_path / "league")
    assert sorted(len(m.records) for m in league.matches.values()) == [4, 4, 4]
    # A longer run resumes too: --steps may grow.
    longer = attrs.evolve(settings, steps=30)
    run(longer, NumpyLearner(2), OpponentPool("pfsp", seed=0), tmp_path, runner=serial, echo=lambda _: None,
        resume=True)
    assert selfplay.finished_generations(tmp_path) == 3


def test_ctrl_c_in_the_command_is_one_line(tmp_path, monkeypatch, capsys):
    from training import ppo

    monkeypatch.setattr(ppo.PPOLearner, "for_selfplay", classmethod(lambda cls, pool, config, **kw: StopAt(0, stop=1)))
    rc = selfplay.main(["--steps", "5", "--stage", "5", "--games", "4", "--gate", "none", "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err.strip()
    assert rc == 130 and err.splitlines() == [err] and "0 finished generations kept" in err and "--resume" in err
    rc = selfplay.main(["--steps", "5", "--stage", "5", "--games", "4", "--gate", "none", "--out", str(tmp_path / "run")])
    assert rc == 2 and "already holds a run" in capsys.readouterr().err


def test_resume_after_a_stop_in_the_league_keeps_the_saved_checkpoint(tmp_path):
    settings = TrainConfig(steps=10, stage=10, sampling="uniform", games=4, balls=1, seed=5, league_layout=SMALL,
                           gate=None)
    serial = evaluation.Runner(backend="serial")
    run(settings, NumpyLearner(0), OpponentPool("uniform", seed=0), tmp_path, runner=serial, echo=lambda _: None)
    (tmp_path / "gen_001" / "ratings.json").unlink()  # as if stopped during its league games
    weights = (tmp_path / "gen_001" / "weights.npz").read_bytes()
    learner = StopAt(1, stop=1)  # training now would be a Ctrl-C
    run(settings, learner, OpponentPool("uniform", seed=0), tmp_path, runner=serial, echo=lambda _: None, resume=True)
    assert learner.restored == "gen_001" and learner.calls == 0
    assert (tmp_path / "gen_001" / "weights.npz").read_bytes() == weights
    assert selfplay.finished_generations(tmp_path) == 1


def test_a_checkpoint_trained_under_standard_rules_places_the_cue_ball_and_calls(tmp_path):
    from pool_marl import Action, eight_ball_v0
    from pool_marl.table_state import HEAD_STRING

    view = LearnerView("canonical", "discrete", rules="standard")
    rng = np.random.default_rng(0)
    layers = [(rng.normal(size=(55, 8)), np.zeros(8)), (rng.normal(size=(8, view.candidates.n)),
                                                        np.zeros(view.candidates.n))]
    path = save_checkpoint(tmp_path / "std", layers, view, {})
    player = agents.make(str(path), seed=0, rules="standard")
    env = eight_ball_v0.env(rules="standard", noise=False)
    env.reset(seed=1)
    action = player.act(env.observe("player_0"))  # the break: ball in hand in the kitchen
    assert isinstance(action, Action) and action.cue is not None and action.cue[1] <= HEAD_STRING
    env.step(action)
    assert not env.infos["player_0"]["shot"]["placement_moved"]  # a legal placement as chosen
    with pytest.raises(ValueError, match="trained under 'standard'"):
        agents.make(str(path), seed=0, rules="classroom")


def test_seeds_run_one_league_each_and_plot_the_band(tmp_path, monkeypatch, capsys):
    from training import ppo

    made = []

    def learner(cls, pool, config, **kw):
        made.append(config.seed)
        return NumpyLearner(config.seed)

    monkeypatch.setattr(ppo.PPOLearner, "for_selfplay", classmethod(learner))
    argv = ["--seeds", "3,4,5", "--steps", "10", "--stage", "10", "--games", "4", "--gate", "none", "--balls", "1",
            "--league-layout",
            json.dumps(SMALL), "--out", str(tmp_path / "run")]
    assert selfplay.main(argv) == 0
    assert made == [3, 4, 5]
    for seed in (3, 4, 5):
        folder = tmp_path / "run" / f"seed_{seed}"
        assert json.loads((folder / "config.json").read_text())["seed"] == seed
        assert selfplay.finished_generations(folder) == 1
    assert (tmp_path / "run" / "curves.png").stat().st_size > 0
    assert (tmp_path / "run" / "curves.csv").read_text().splitlines()[0] == "step,mean_won,low,high,seed_3,seed_4,seed_5"
    assert "learning curves over seeds 3, 4, 5" in capsys.readouterr().out
    assert selfplay.main(argv) == 2  # every seed's folder is used now
    assert "already holds a run" in capsys.readouterr().err


class Forfeiter(RandomAgent):
    """Forfeits every game at its first decision: a player every other beats."""

    name = "forfeiter"

    def act(self, observation):
        raise RuntimeError("resigns")


class Scripted:
    """A checkpoint kind whose directory names the player it plays (``params.plays``)."""

    def __init__(self, path, plays, seed=None, **kw):
        self.player = Forfeiter(seed) if plays == "forfeiter" else agents.make(plays, seed=seed)
        self.name = Path(path).name

    def act(self, observation):
        return self.player.act(observation)

    def reset(self, seed=None):
        self.player.reset(seed)


class ScriptedLearner(NumpyLearner):
    """Its generations play as ``plays[k]`` (a player of known strength), whatever it learned."""

    def __init__(self, plays):
        super().__init__(0)
        self.plays = list(plays)

    def save(self, path, settings):
        path = Path(path)
        path.mkdir(parents=True, exist_ok=True)
        (path / "player.json").write_text(json.dumps({"player": "scripted", "params": {"plays": self.plays.pop(0)}}))
        (path / "settings.json").write_text(json.dumps({"steps_trained": self.steps, **settings}))
        return path

    def restore(self, path):
        self.steps = json.loads((Path(path) / "settings.json").read_text())["steps_trained"]


@pytest.fixture
def scripted(monkeypatch):
    monkeypatch.setitem(agents.registry.CHECKPOINTS, "scripted", Scripted)
    monkeypatch.setitem(agents.registry.REGISTRY, "forfeiter", Forfeiter)


def test_a_generation_becomes_the_best_only_if_its_sequential_test_accepts(tmp_path, scripted):
    """The first anchor forfeits every game: generation 1 (random) beats it, H1, the
    best; generation 2 forfeits every game: H0 against generation 1, which stays the best."""
    config = TrainConfig(steps=20, stage=10, sampling="best", games=4, seed=5, anchors=("forfeiter",),
                         league_layout=SMALL, gate=(0.0, 400.0), gate_alpha=0.2, gate_beta=0.2, gate_games=16)
    pool, lines = OpponentPool("best", seed=0), []
    run(config, ScriptedLearner(["random", "forfeiter"]), pool, tmp_path, runner=evaluation.Runner(backend="serial"),
        echo=lines.append)
    gates = json.loads((tmp_path / "gates.json").read_text())
    assert [(g["label"], g["against"], g["decision"], g["best"]) for g in gates] == [
        ("gen_001", "forfeiter", "H1", "gen_001"), ("gen_002", "gen_001", "H0", "gen_001")]
    assert all(0 < g["games"] < 16 for g in gates)  # stopped by the test, not by the cap
    assert gates[0]["test"].startswith("SPRT [0, 400] accepted H1 after")
    assert json.loads((tmp_path / "best.json").read_text()) == {"label": "gen_001", "spec": str(tmp_path / "gen_001"),
                                                                "generation": 1}
    assert pool.labels[pool.best] == "gen_001" and list(pool.probabilities()) == [0.0, 1.0, 0.0]
    assert "gate: gen_001 vs forfeiter (the best): SPRT [0, 400] accepted H1" in lines[0]
    assert lines[1].rstrip().endswith("gen_001 stays the best")
    assert evaluation.load_match(tmp_path / "gates" / "gen_002").config.labels == ("gen_002", "gen_001")
    assert json.loads((tmp_path / "gates" / "gen_002" / "summary.json").read_text())["sprt"]["decision"] == "H0"
    logged = read_scalars(next((tmp_path / "tb").iterdir()))
    assert [(s, v) for s, tag, v in logged if tag == "gate/accepted"] == [(10, 1.0), (20, 0.0)]
    # Resumed longer, the best is the stored one: generation 3 (random) is tested against gen_001.
    longer = attrs.evolve(config, steps=30)
    pool = OpponentPool("best", seed=0)
    run(longer, ScriptedLearner(["forfeiter"]), pool, tmp_path, runner=evaluation.Runner(backend="serial"),
        echo=lambda _: None, resume=True)
    assert pool.labels[pool.best] == "gen_001"
    assert [g["against"] for g in json.loads((tmp_path / "gates.json").read_text())] == ["forfeiter", "gen_001",
                                                                                          "gen_001"]


def test_without_a_gate_every_generation_is_the_best(tmp_path, scripted):
    config = TrainConfig(steps=20, stage=10, games=4, seed=5, anchors=("random",), league_layout=SMALL, gate=None)
    lines = []
    run(config, ScriptedLearner(["forfeiter", "forfeiter"]), OpponentPool("best", seed=0), tmp_path,
        runner=evaluation.Runner(backend="serial"), echo=lines.append)
    assert [g["best"] for g in json.loads((tmp_path / "gates.json").read_text())] == ["gen_001", "gen_002"]
    assert not (tmp_path / "gates").exists() and "gate: gen_002 is the best (no gate)" in lines[-1]


def test_the_self_play_league_grows_from_the_command_line(tmp_path, capsys):
    """``pool-arena league LABEL=DIR --out OUT/league``: the run's settings (no decision
    limit, its layout and games a pair), only the new player's pairs played."""
    from evaluation.cli import main

    config = TrainConfig(steps=10, stage=10, games=4, seed=5, league_layout=SMALL, gate=None)
    run(config, NumpyLearner(0), OpponentPool("uniform", seed=0), tmp_path, runner=evaluation.Runner(backend="serial"),
        echo=lambda _: None)
    old = (tmp_path / "league" / "random-vs-gen_001" / "games.jsonl").read_bytes()
    mine = save_checkpoint(tmp_path / "elsewhere" / "mine", random_layers(9), VIEW, {})
    assert main(["league", f"mine={mine}", "--out", str(tmp_path / "league"), "--backend", "serial",
                 "--no-progress"]) == 0, capsys.readouterr().err
    league = evaluation.load_league(tmp_path / "league")
    assert league.config.labels == ("random", "gen_001", "mine") and league.config.settings.decision_timeout is None
    assert (tmp_path / "league" / "random-vs-gen_001" / "games.jsonl").read_bytes() == old
    assert sorted(len(m.records) for m in league.matches.values()) == [4, 4, 4]
