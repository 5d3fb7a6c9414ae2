"""The self-play toolkit without the RL extra: opponent sampling, the growing league,
checkpoints as plug-in players, and the loop driven by a small numpy learner."""

import json

import numpy as np
import pytest

import agents
import evaluation
from pool_marl.curriculum import RandomLayout
from pool_marl.wrappers import LearnerView, SingleAgentEnv
from training.learned import LearnedPlayer, save_checkpoint
from training.selfplay import OpponentPool, SelfPlaySettings, run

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

    def save(self, path, settings):
        return save_checkpoint(path, self.layers, VIEW, {"steps_trained": self.steps, **settings})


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
    with pytest.raises(ValueError, match="sampling"):
        OpponentPool("best")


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
    m = evaluation.play_match(str(path), "random", games=4, seed=3, settings=evaluation.GameSettings(layout=SMALL),
                              runner=evaluation.Runner(workers=1))
    assert len(m.records) == 4 and not any(r["forfeit"] for r in m.records)


def test_loop_grows_the_league_and_writes_ratings(tmp_path):
    settings = SelfPlaySettings(generations=2, steps=10, sampling="uniform", games=4, balls=1, seed=5,
                                league_layout=SMALL)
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
