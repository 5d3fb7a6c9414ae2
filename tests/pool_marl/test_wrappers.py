"""The Gymnasium adapters: checkers, vector envs, the opponent inside step, re-deals,
the observation and action modes, and the parallel route for the two-player game."""

import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import agents  # noqa: F401  (registers the Gymnasium ids with opponents)
import pool_marl
from pool_marl import TableState, eight_ball_v0
from pool_marl.action import HIGH, LOW
from pool_marl.curriculum import RandomLayout
from pool_marl.geometry import aim_phi
from pool_marl.table_state import Group
from pool_marl.wrappers import CandidateShots, LearnerView, PotTaskEnv, SingleAgentEnv, canonical

# The 8 on the diagonal to the bottom-left pocket, the cue ball behind it on that line.
EIGHT_TO_LB = {"cue": (0.45, 0.45), "8": (0.2, 0.2), "1": (0.8, 1.5), "9": (0.2, 1.5)}


def pot_the_eight(obs):
    """An opponent that fires the cue ball straight at the 8 (an early 8: it loses)."""
    state = pool_marl.decode_observation(obs)
    return np.array([2.5, aim_phi(state.position("cue"), state.position("8")), 0, 0, 0])


def miss(obs):
    """A soft shot along +x (from EIGHT_TO_LB's cue ball it hits nothing: a foul)."""
    return np.array([0.5, 0.0, 0, 0, 0])


class FirstTable:
    """Layouts: ``first`` for the first game, then a 3-ball random table."""

    def __init__(self, first):
        self.first, self.calls = first, 0

    def __call__(self, rng, groups):
        self.calls += 1
        return self.first if self.calls == 1 else RandomLayout(n=3)(rng, groups)


@pytest.mark.parametrize("kw", [{}, {"observation": "canonical", "actions": "unit"},
                                {"observation": "canonical", "actions": "discrete"},
                                {"observation": "shots", "actions": "discrete"}])
def test_single_agent_passes_check_env(kw):
    env = gymnasium.make("pool_marl/EightBall3-v0", opponent="random", opponent_seed=0, **kw)
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("kw", [{}, {"actions": "discrete", "observation": "raw"},
                                {"actions": "discrete", "observation": "shots"}])
def test_pot_task_passes_check_env(kw):
    check_env(gymnasium.make("pool_marl/PotTask-v0", **kw).unwrapped, skip_render_check=True)


def test_import_does_not_import_agents():
    """The base layer registers what it has; the ids with opponents come with agents."""
    code = "import sys, gymnasium, pool_marl; assert 'pool_marl/PotTask-v0' in gymnasium.registry; " \
           "assert 'pool_marl/EightBall-v0' not in gymnasium.registry; " \
           "assert 'agents' not in sys.modules, 'pool_marl imported agents'; " \
           "env = gymnasium.make('agents:pool_marl/EightBall-v0', opponent='random'); assert 'agents' in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_make_with_a_named_opponent_and_an_object():
    env = gymnasium.make("pool_marl/EightBall-v0", opponent="basic_pro", opponent_seed=3)
    assert type(env.unwrapped.opponent).__name__ == "BasicAgentPro"
    env = gymnasium.make("pool_marl/EightBall-v0", opponent=miss)
    assert env.unwrapped.opponent is miss
    with pytest.raises(TypeError, match="opponent"):
        SingleAgentEnv(opponent=42)
    with pytest.raises(ValueError, match="seat"):
        SingleAgentEnv(miss, seat=2)


@pytest.mark.parametrize("vector", [gymnasium.vector.SyncVectorEnv, gymnasium.vector.AsyncVectorEnv])
def test_vector_envs_with_two_envs(vector):
    fns = [lambda: gymnasium.make("pool_marl/EightBall3-v0", opponent="random", observation="canonical",
                                  actions="unit", seat=1) for _ in range(2)]
    envs = vector(fns)
    try:
        obs, info = envs.reset(seed=5)
        assert obs.shape == (2, 52) and obs.dtype == np.float32
        assert list(info["seat"]) == [1, 1]
        envs.action_space.seed(0)
        for _ in range(6):
            obs, reward, term, trunc, info = envs.step(envs.action_space.sample())
            assert reward.shape == (2,) and info["result"].dtype == np.float64
            assert info["foul"].shape == (2,) and info["winner"].dtype.kind == "i"
    finally:
        envs.close()


def test_opponent_shots_and_rewards_play_inside_step():
    env = SingleAgentEnv(pot_the_eight, seat=0, layouts=FirstTable(EIGHT_TO_LB), noise=False)
    obs, info = env.reset(seed=0)
    assert info["opponent_shots"] == 0 and info["seat"] == 0
    obs, reward, terminated, truncated, info = env.step(miss(env.game.observe("player_0")))
    assert info["foul"] == "no_contact" and info["opponent_shots"] == 1
    assert terminated and not truncated
    assert info["end"] == "eight_early" and info["winner"] == 0 and info["result"] == 1.0
    assert reward == 1.0
    with pytest.raises(RuntimeError, match="reset"):
        env.step(miss(env.game.observe("player_0")))


def test_a_game_the_opponent_ends_first_is_dealt_again():
    layouts = FirstTable(EIGHT_TO_LB)
    env = SingleAgentEnv(pot_the_eight, seat=1, layouts=layouts, noise=False)
    obs, info = env.reset(seed=0)
    assert info["redeals"] == 1 and env.total_redeals == 1 and layouts.calls == 2
    assert env.game.agent_selection == "player_1" and not any(env.game.terminations.values())
    assert isinstance(info["opponent_shots"], int) and info["result"] == -1.0


def test_seats_alternate_from_a_seeded_reset():
    env = SingleAgentEnv(miss, layouts=RandomLayout(n=2), noise=False)
    seats = [env.reset(seed=1 if k == 0 else None)[1]["seat"] for k in range(3)]
    assert seats == [0, 1, 0]
    assert env.reset(seed=1)[1]["seat"] == 0


def test_unit_actions_map_onto_the_box():
    view = LearnerView(actions="unit")
    state = TableState.from_layout(EIGHT_TO_LB)
    assert np.allclose(view.to_action(-np.ones(5, np.float32), state), LOW)
    assert np.allclose(view.to_action(np.ones(5, np.float32), state), HIGH)


def test_discrete_mode_masks_and_plays_candidates():
    env = SingleAgentEnv(miss, seat=0, observation="canonical", actions="discrete", layouts=RandomLayout(n=3),
                         noise=False)
    obs, info = env.reset(seed=2)
    k = CandidateShots().n
    assert env.action_space.n == k == 144
    mask = obs["action_mask"]
    assert mask.dtype == np.int8 and mask.shape == (k,) and mask.any()
    assert np.array_equal(mask, info["action_mask"]) and np.array_equal(mask.astype(bool), env.action_masks())
    state = env.game.table_state
    legal = set(env.game.rules.legal_targets(state))
    targets = CandidateShots().targets(state)
    for i in np.flatnonzero(mask):
        assert targets[i // 18] in legal  # 6 pockets x 3 speeds per target
    env.step(int(np.flatnonzero(mask)[0]))
    with pytest.raises(ValueError, match="integer"):
        env.reset(seed=2)
        env.step(k)


def test_candidate_mask_follows_the_legal_targets():
    on_eight = TableState.from_layout({"cue": (0.5, 0.5), "8": (0.5, 1.0), "9": (0.3, 1.5)})
    actions, mask = CandidateShots().shots(on_eight, pool_marl.get_ruleset("classroom"))
    assert mask[7 * 18:].any() and not mask[: 7 * 18].any()  # only the 8's slots
    assert actions.shape == (144, 5) and np.all(actions[:, 0] >= 0.5)


def test_shot_features_describe_each_candidate():
    from pool_marl.wrappers.candidates import FEATURES, N_FEATURES

    # The 1 straight in to the bottom-left pocket from the cue ball; the 9 sits on the
    # cue ball's path to the 2 (solids: seat 0's group).
    layout = {"cue": (0.45, 0.45), "1": (0.2, 0.2), "2": (0.45, 1.45), "9": (0.45, 0.95), "8": (0.8, 1.8)}
    state = TableState.from_layout(layout, groups=(Group.SOLID, Group.STRIPE))
    rules = pool_marl.get_ruleset("classroom")
    shots = CandidateShots()
    f = shots.features(state, rules)
    assert f.shape == (144, N_FEATURES) == (144, len(FEATURES)) and f.dtype == np.float32
    assert np.all(np.abs(f) <= 1)
    col = {name: i for i, name in enumerate(FEATURES)}
    assert np.array_equal(f[:, col["legal"]], shots.shots(state, rules)[1])
    lb = list(pool_marl.table_state.POCKETS).index("lb")
    one, two = (0 * 6 + lb) * 3, 1 * 6 * 3  # slot of (the 1, lb, slowest); the 2's first slot
    assert f[one, col["cut"]] < 0.01 and f[one, col["cue_path_clearance"]] == 1.0
    assert f[two, col["cue_path_clearance"]] < 0.5  # the 9 blocks the way to the 2
    assert f[7 * 18, col["is_eight"]] == 1 and f[0, col["is_eight"]] == 0
    assert f[0, col["own_left"]] == pytest.approx(2 / 7) and f[0, col["their_left"]] == pytest.approx(1 / 7)
    view = LearnerView("shots", "discrete")
    assert np.array_equal(view.observe(state, 0)["observation"], f.reshape(-1))
    with pytest.raises(ValueError, match="shots"):
        LearnerView("shots", "unit")


def test_canonical_observation_puts_own_group_first():
    layout = {"cue": (0.5, 0.5), "1": (0.2, 0.3), "9": (0.7, 1.2), "8": (0.5, 1.6)}
    solid_seat0 = TableState.from_layout(layout, groups=(Group.SOLID, Group.STRIPE))
    stripe_seat1 = TableState.from_layout(layout, groups=(Group.SOLID, Group.STRIPE), shooter=1)
    a = canonical.encode(solid_seat0, 0, 60)
    b = canonical.encode(stripe_seat1, 1, 60)
    assert a.dtype == np.float32 and a.shape == (52,) and np.all(np.abs(a) <= 1)
    assert a[5] == 0 and b[5] == 0  # own first ball is on the table in both views
    assert np.allclose(a[3:5], canonical.encode(solid_seat0, 0, 60)[3:5])
    assert np.allclose(b[3:5], a[24:26])  # seat 1's own first ball is the 9 = seat 0's first opponent ball
    assert canonical.observation_space().contains(a)


def test_pot_task_reward_is_a_legal_own_pot():
    env = PotTaskEnv(n=2, actions="discrete", observation="canonical")
    rewards = []
    for seed in range(12):
        obs, _ = env.reset(seed=seed)
        straight = int(np.flatnonzero(obs["action_mask"])[0])
        _, r, term, trunc, info = env.step(straight)
        assert term and not trunc and r == float(info["potted"])
        assert not info["potted"] or (info["foul"] == "" and info["own_pocketed"] + (r > 0) >= 1)
        rewards.append(r)
    assert 0 < sum(rewards) < len(rewards)


def test_pot_task_noise_schedule_goes_from_zero_to_table_one():
    from pool_marl.curriculum import LinearSchedule

    env = PotTaskEnv(n=1, noise=LinearSchedule(2))
    scales = []
    for k in range(4):
        env.reset(seed=0 if k == 0 else None)
        scales.append(env.step(env.action_space.sample())[4]["noise_scale"])
    assert scales == [0.0, 0.5, 1.0, 1.0]


def test_turn_based_parallel_plays_repeated_turns():
    from pettingzoo.utils.conversions import turn_based_aec_to_parallel

    par = turn_based_aec_to_parallel(eight_ball_v0.env(noise=False))
    one_to_lb = {"cue": (0.45, 0.45), "1": (0.2, 0.2), "9": (0.8, 1.5), "8": (0.2, 1.5)}
    obs, _ = par.reset(seed=3, options={"layout": one_to_lb})
    state = pool_marl.decode_observation(obs["player_0"])
    pot = np.array([2.5, aim_phi(state.position("cue"), state.position("1")), 0, 0, 0])
    obs, rewards, terms, truncs, infos = par.step({"player_0": pot, "player_1": np.zeros(5)})
    assert infos["player_0"]["shot"]["own_pocketed"] == ["1"]
    assert infos["player_0"]["active_agent"] == "player_0"  # potted: the same agent shoots again
    steps = 0
    while par.agents and steps < 300:
        par.step({a: par.action_space(a).sample() for a in par.agents})
        steps += 1
    assert not par.agents  # the game ran to its end through the converter


def test_supersuit_vector_route_when_installed():
    ss = pytest.importorskip("supersuit")
    from pettingzoo.utils.conversions import turn_based_aec_to_parallel

    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(turn_based_aec_to_parallel(eight_ball_v0.env())),
                                2, num_cpus=0, base_class="gymnasium")
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (4, 52)  # 2 envs x 2 agents
    for _ in range(20):
        obs, rew, term, trunc, info = vec.step(np.stack([vec.action_space.sample() for _ in range(4)]))
    assert rew.shape == (4,)


class Flaky:
    """Misses, then fails on its ``fail_at``-th decision (1-based): a NaN action or a raise."""

    def __init__(self, fail_at, how):
        self.fail_at, self.how, self.calls = fail_at, how, 0

    def act(self, obs):
        self.calls += 1
        if self.calls == self.fail_at:
            if self.how == "raise":
                raise RuntimeError("opponent bug")
            return np.array([np.nan, 0, 0, 0, 0])
        return miss(obs)


@pytest.mark.parametrize("how", ["nan", "raise"])
def test_an_opponent_failure_is_the_opponent_s_and_the_episode_stops(how):
    from pool_marl.wrappers import OpponentError

    env = SingleAgentEnv(Flaky(1, how), seat=0, layouts=FirstTable(EIGHT_TO_LB), noise=False)
    env.reset(seed=0)
    with pytest.raises(OpponentError, match=r"the opponent \(player_1\) failed") as e:
        env.step(miss(env.game.observe("player_0")))
    assert "call reset()" in str(e.value)
    with pytest.raises(RuntimeError, match="reset"):  # never the learner's shot in the opponent's seat
        env.step(miss(env.game.observe("player_0")))
    assert env.game.agent_selection == "player_1"


def test_an_opponent_failure_in_reset_stops_a_live_episode():
    from pool_marl.wrappers import OpponentError

    env = SingleAgentEnv(Flaky(2, "raise"), seat=1, layouts=FirstTable(EIGHT_TO_LB), noise=False)
    env.reset(seed=0)  # the opponent breaks (a miss): the learner's turn
    with pytest.raises(OpponentError, match="opponent bug"):
        env.reset()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(miss(env.game.observe("player_1")))


def test_the_learner_s_own_bad_action_is_a_value_error_and_the_game_goes_on():
    env = SingleAgentEnv(miss, seat=0, layouts=FirstTable(EIGHT_TO_LB), noise=False)
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(np.array([np.nan, 0, 0, 0, 0]))
    env.step(miss(env.game.observe("player_0")))  # still the learner's turn, the game as it was
