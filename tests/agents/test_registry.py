import numpy as np
import pytest

import agents
from agents import Policy
from agents.basic import BasicAgent
from agents.basic_pro import BasicAgentPro
from agents.new_agent import NewAgent
from agents.random_agent import RandomAgent
from pool_marl import eight_ball_v0, get_ruleset
from tests.agents.conftest import MID_GAME, in_bounds


@pytest.mark.parametrize("name, cls", [("basic", BasicAgent), ("basic_pro", BasicAgentPro),
                                       ("new", NewAgent), ("random", RandomAgent)])
def test_make_by_name(name, cls):
    p = agents.make(name, seed=1)
    assert isinstance(p, cls) and isinstance(p, Policy) and p.name == name


def test_make_by_path_and_params():
    p = agents.make("agents.new_agent:NewAgent", seed=0, n_local=3)
    assert isinstance(p, NewAgent) and p.n_local == 3


@pytest.mark.parametrize("name, params", [("new", {}), ("basic_pro", {}), ("random", {}),
                                          ("basic", {"init_points": 4, "n_iter": 1})])
def test_plays_in_the_env_loop(name, params):
    env = eight_ball_v0.env(noise=True)
    env.reset(seed=1, options={"layout": MID_GAME})
    player = agents.make(name, seed=1, **params)
    for k, agent in enumerate(env.agent_iter(max_iter=3)):
        obs, _, term, trunc, _ = env.last()
        if term or trunc:
            env.step(None)
            continue
        before = obs.copy()
        action = player.act(obs)
        np.testing.assert_array_equal(obs, before)
        assert in_bounds(action)
        env.step(action)


class _NoRules:
    name = "no_rules"

    def __init__(self, seed=None):
        self.seed = seed

    def act(self, observation):
        return np.array([1.0, 0.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("name", ["basic", "basic_pro", "new", "random"])
def test_make_hands_the_ruleset_to_the_player(name):
    ruleset = get_ruleset("classroom")
    p = agents.make(name, seed=0, rules=ruleset)
    assert p.rules is ruleset
    assert agents.make(name, seed=0).rules.name == "classroom"  # the default


def test_make_skips_rules_for_a_player_without_the_argument():
    agents.register("no_rules_test", _NoRules)
    try:
        p = agents.make("no_rules_test", seed=3, rules="classroom")
        assert isinstance(p, _NoRules) and p.seed == 3
    finally:
        agents.REGISTRY.pop("no_rules_test")


@pytest.mark.parametrize("name", sorted(agents.registry.VARIANTS))
def test_variants_are_the_base_player_with_their_params(name):
    from agents.champion import ChampionAgent
    from evaluation.config import PlayerSpec

    base, params = agents.registry.VARIANTS[name]
    p = PlayerSpec(name).build(rules="standard")  # as a match's worker builds it
    assert isinstance(p, ChampionAgent) and base == "champion" and p.rules.name == "standard"
    for key, value in params.items():
        got = {"book": bool(p.breaks), "position": p.leave.geometric}.get(key, getattr(p, key, None))
        assert got == value, key
    assert agents.make(name, seed=0, budget=10.0).budget == 10.0  # the caller's params win


def test_the_ablation_commands_name_every_variant_and_parse():
    import shlex
    import subprocess
    import sys
    from pathlib import Path

    from evaluation.cli import _parser

    script = Path(__file__).parents[2] / "benchmarks" / "champion_ablation.py"
    lines = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, check=True).stdout.split("\n")
    args = [_parser().parse_args(shlex.split(line)[3:]) for line in lines if line]
    assert sorted(a.players[0].spec for a in args) == sorted(agents.registry.VARIANTS)
    assert all(a.players[1].spec == "basic_pro" and a.games >= 80
               and a.out.endswith(f"{a.players[0].spec}_vs_basic_pro") for a in args)


def test_the_ablation_commands_give_each_folder_its_recorded_games():
    import json
    import shlex
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).parents[2]
    lines = subprocess.run([sys.executable, str(root / "benchmarks" / "champion_ablation.py")], capture_output=True,
                           text=True, check=True).stdout.split("\n")
    checked = 0
    for line in filter(None, lines):
        words = shlex.split(line)
        out = words[words.index("--out") + 1]
        assert out.startswith("runs/ablation/"), line  # by default into the ignored runs/
        folder = root / "benchmarks/results/strength" / Path(out).name
        if (folder / "match.json").is_file():
            games = json.loads((folder / "match.json").read_text())["games"]
            assert int(words[words.index("--games") + 1]) == games, line
            checked += 1
    assert checked >= 2
    resume = subprocess.run([sys.executable, str(root / "benchmarks" / "champion_ablation.py"), "--into",
                             "benchmarks/results/strength"], capture_output=True, text=True, check=True).stdout
    assert all(shlex.split(line)[-1].startswith("benchmarks/results/strength/") for line in resume.splitlines())
