"""In-memory players in matches, and a league that grows by a player."""

import pytest

import agents
import evaluation
from agents.random_agent import RandomAgent
from pool_marl.config import GameConfig

SMALL = {"cue": [0.5, 0.5], "1": [0.5, 1.2], "9": [0.3, 1.6], "8": [0.7, 1.6]}
SETTINGS = evaluation.GameSettings(GameConfig(layout=SMALL, noise=False))
SERIAL = evaluation.Runner(backend="serial")


def soft(observation):
    """A callable player: the same soft shot every time."""
    return [1.0, 90.0, 0.0, 0.0, 0.0]


def test_play_match_takes_player_objects_and_callables():
    m = evaluation.play_match(RandomAgent(seed=1), soft, games=4, seed=2, settings=SETTINGS, runner=SERIAL)
    assert m.config.labels == ("random", "soft") and len(m.records) == 4
    again = evaluation.play_match(agents.make("random", seed=1), soft, games=4, seed=2, settings=SETTINGS,
                                  runner=SERIAL)
    def played(result):
        return [[shot.requested for shot in r.shots] for r in result.records]

    assert played(again) == played(m)  # every game plays a fresh copy of the object


def test_objects_in_worker_processes_must_pickle():
    m = evaluation.play_match(RandomAgent(seed=1), "random", games=4, seed=2, settings=SETTINGS,
                              runner=evaluation.Runner(workers=1))
    assert len(m.records) == 4
    with pytest.raises(ValueError, match="cannot be sent to worker"):
        evaluation.play_match(lambda obs: soft(obs), "random", games=4, seed=2, settings=SETTINGS,
                              runner=evaluation.Runner(workers=1))
    with pytest.raises(TypeError, match="act"):
        evaluation.play_match(42, "random", games=4, seed=2, settings=SETTINGS, runner=SERIAL)


def test_a_league_grows_by_a_player_without_replaying_old_pairs(tmp_path):
    out = tmp_path / "league"
    two = ["random", "agents.random_agent:RandomAgent"]
    first = evaluation.run_league(two, games=4, seed=3, out=out, settings=SETTINGS, runner=SERIAL)
    old = first.matches[(0, 1)].records
    third = evaluation.PlayerSpec("random", label="third")
    grown = evaluation.run_league([*two, third], games=4, seed=3, out=out, settings=SETTINGS, runner=SERIAL)
    assert grown.matches[(0, 1)].records == old  # read back, not played again
    assert sorted(len(m.records) for m in grown.matches.values()) == [4, 4, 4]
    assert [r.label for r in sorted(grown.ratings, key=lambda r: r.label)] == sorted([*two, "third"])
    # Named again in any order, or left out, the stored players keep their places: nothing to play.
    again = evaluation.run_league([third, two[1]], games=4, seed=3, out=out, settings=SETTINGS, runner=SERIAL)
    assert again.config == grown.config and again.matches[(0, 2)].records == grown.matches[(0, 2)].records
    with pytest.raises(ValueError, match="'third' is 'random' in the league .* not 'basic'"):
        evaluation.run_league([evaluation.PlayerSpec("basic", label="third")], games=4, seed=3, out=out,
                              settings=SETTINGS, runner=SERIAL)
