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
from pool_marl.config import GameConfig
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


MODES = [{"observation": "raw", "actions": "box"}, {"observation": "canonical", "actions": "box"},
         {"observation": "canonical", "actions": "unit"}, {"observation": "canonical", "actions": "discrete"},
         {"observation": "raw", "actions": "discrete"}, {"observation": "shots", "actions": "discrete"}]
RULES = ["classroom", "standard"]


@pytest.mark.parametrize("rules", RULES)
@pytest.mark.parametrize("kw", MODES, ids=lambda kw: f"{kw['observation']}-{kw['actions']}")
def test_single_agent_passes_check_env(kw, rules):
    env = gymnasium.make("pool_marl/EightBall3-v0", opponent="random", opponent_seed=0, rules=rules, **kw)
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("rules", RULES)
@pytest.mark.parametrize("kw", MODES, ids=lambda kw: f"{kw['observation']}-{kw['actions']}")
def test_pot_task_passes_check_env(kw, rules):
    check_env(gymnasium.make("pool_marl/PotTask-v0", rules=rules, **kw).unwrapped, skip_render_check=True)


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


@pytest.mark.parametrize("rules", RULES)
@pytest.mark.parametrize("vector", [gymnasium.vector.SyncVectorEnv, gymnasium.vector.AsyncVectorEnv])
def test_vector_envs_with_two_envs(vector, rules):
    size = 52 if rules == "classroom" else 55
    for actions in ("box", "unit", "discrete"):
        fns = [lambda: gymnasium.make("agents:pool_marl/EightBall3-v0", opponent="random", observation="canonical",
                                      actions=actions, seat=1, rules=rules) for _ in range(2)]
        envs = vector(fns)
        try:
            obs, info = envs.reset(seed=5)
            assert list(info["seat"]) == [1, 1]
            if actions != "discrete":
                assert obs.shape == (2, size) and obs.dtype == np.float32
            else:
                assert obs["observation"].shape == (2, size) and obs["action_mask"].shape == (2, 144)
                masks = envs.call("action_masks")
                assert [m.dtype for m in masks] == [bool, bool]
                assert np.array_equal(np.stack(masks), obs["action_mask"].astype(bool))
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


def test_pot_task_plays_the_game_config_s_noise_rules_and_event_cap():
    from pool_marl.noise import NoiseModel

    env = PotTaskEnv(n=2, noise=0.5, config=GameConfig(noise={"V0": 0.2}, rules="standard", max_events=300))
    env.reset(seed=1)
    shot = env.shot(env.action_space.sample())
    assert shot["noise"] == NoiseModel((0.1, 0.05, 0.05, 0.0015, 0.0015))  # half of the game's noise
    assert (shot["max_events"], shot["rules"].name, env.view.rules.name) == (300, "standard", "standard")
    env = PotTaskEnv(n=2, noise=1.0, config=GameConfig(noise=False))
    env.reset(seed=1)
    assert env.shot(env.action_space.sample())["noise"] is None  # the game has none to scale
    # the default game is Table I: a share of it is that scale of Table I, bit for bit
    env = PotTaskEnv(n=2, noise=0.37)
    env.reset(seed=1)
    assert env.shot(env.action_space.sample())["noise"] == NoiseModel.from_spec(0.37)


@pytest.mark.parametrize("config, message", [
    (GameConfig(layout={"cue": (0.5, 0.5), "8": (0.5, 1.5)}), "draws its own tables"),
    (GameConfig(reward="shaped"), "rewards a legal pot"),
    ("standard", "expected a GameConfig"),
])
def test_pot_task_refuses_a_config_it_cannot_play(config, message):
    with pytest.raises(ValueError, match=message):
        PotTaskEnv(n=1, config=config)


def test_pot_task_s_game_keywords_are_the_config_s_fields():
    env = PotTaskEnv(n=1, config=GameConfig(noise=0.5), rules="standard", max_events=300)
    assert env.config == GameConfig(noise=0.5, rules="standard", max_events=300)
    with pytest.raises(TypeError):
        PotTaskEnv(n=1, max_shots=3)  # not a field of the game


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


# -- under both rulesets: truncation, the mask, ball in hand and the call -------------------------------------------

def test_the_standard_shot_limit_is_a_truncation_and_the_classroom_s_a_termination():
    from pool_marl.rules import Classroom, Standard
    from pool_marl.wrappers import single_agent

    layout = {"cue": (0.45, 0.45), "1": (0.8, 1.5), "9": (0.2, 1.5), "8": (0.3, 1.8)}
    for rules, terminated, truncated in ((Standard(max_shots=2), False, True), (Classroom(max_shots=2), True, False)):
        opponent = agents.make("random", seed=0, rules=rules)
        env = SingleAgentEnv(opponent, seat=0, layouts=FirstTable(layout), noise=False, rules=rules)
        env.reset(seed=0)
        obs, reward, term, trunc, info = env.step({"shot": miss(None)} if rules.name == "standard" else miss(None))
        assert (term, trunc) == (terminated, truncated), rules.name
        assert info["end"] == "shot_limit" and info["shot_count"] == 2 and info["opponent_shots"] == 1
        with pytest.raises(RuntimeError, match="reset"):  # the episode is over either way
            env.step(miss(None))
    assert "`truncated=True, terminated=False`" in single_agent.__doc__


@pytest.mark.parametrize("rules", RULES)
def test_a_masked_slot_is_a_no_op_with_a_penalty_never_a_shot(rules):
    env = SingleAgentEnv(agents.make("random", seed=0, rules=rules), seat=0, observation="canonical",
                         actions="discrete", layouts=RandomLayout(n=3), noise=False, rules=rules, masked_penalty=0.5)
    obs, info = env.reset(seed=2)
    assert info["masked"] is False
    before = env.game.table_state
    banned = int(np.flatnonzero(obs["action_mask"] == 0)[0])
    nxt, reward, term, trunc, info = env.step(banned)
    assert env.game.table_state is before and env.game.last_outcome is None  # no shot was played
    assert reward == -0.5 and not term and not trunc and info["masked"] is True and info["opponent_shots"] == 0
    assert np.array_equal(nxt["observation"], obs["observation"]) and np.array_equal(nxt["action_mask"],
                                                                                     obs["action_mask"])
    _, _, _, _, info = env.step(int(np.flatnonzero(obs["action_mask"])[0]))
    assert info["masked"] is False and env.game.table_state.shot_count >= 1  # a legal slot plays
    task = PotTaskEnv(n=2, actions="discrete", config=GameConfig(rules=rules))
    obs, _ = task.reset(seed=0)
    banned = int(np.flatnonzero(obs["action_mask"] == 0)[0])
    _, reward, term, _, info = task.step(banned)
    assert reward == -1.0 and not term and info["masked"] and task.state is not None
    assert np.array_equal(task.action_masks(), obs["action_mask"].astype(bool))


def test_action_masks_through_gymnasium_s_wrappers():
    env = gymnasium.make("pool_marl/EightBall3-v0", opponent="random", observation="canonical", actions="discrete")
    obs, _ = env.reset(seed=3)
    assert not hasattr(env.unwrapped, "spec") or env.spec.additional_wrappers[-1].name == "ActionMasks"
    assert np.array_equal(env.action_masks(), obs["action_mask"].astype(bool))
    wrapped = gymnasium.wrappers.RecordEpisodeStatistics(env)
    assert np.array_equal(wrapped.get_wrapper_attr("action_masks")(), obs["action_mask"].astype(bool))
    task = gymnasium.make("pool_marl/PotTask-v0", actions="discrete")
    obs, _ = task.reset(seed=0)
    assert np.array_equal(task.action_masks(), obs["action_mask"].astype(bool))


def _standard(layout=None, **kw):
    return pool_marl.get_ruleset("standard").initial_state(np.random.default_rng(0), {"layout": layout, **kw}
                                                           if layout else {})


def test_canonical_observation_carries_ball_in_hand_kitchen_and_break_flags():
    view = LearnerView("canonical", "unit", rules="standard")
    rack = _standard()
    obs = view.observe(rack, 0)
    assert obs.shape == (55,) and view.observation_space().contains(obs)
    assert list(obs[52:]) == [1.0, 1.0, 1.0]  # in hand, kitchen, the break
    anywhere = _standard(EIGHT_TO_LB, ball_in_hand="anywhere")
    assert list(view.observe(anywhere, 0)[52:]) == [1.0, 0.0, 0.0]
    assert list(view.observe(_standard(EIGHT_TO_LB), 0)[52:]) == [0.0, 0.0, 0.0]
    assert LearnerView("canonical", "unit").observe(TableState.from_layout(EIGHT_TO_LB), 0).shape == (52,)


def test_discrete_candidates_place_the_cue_ball_under_ball_in_hand_and_call_on_the_eight():
    from pool_marl import Action
    from pool_marl.geometry import ghost_ball
    from pool_marl.table_state import HEAD_STRING, POCKET_IDS, POCKETS

    rules = pool_marl.get_ruleset("standard")
    view = LearnerView("shots", "discrete", rules=rules)
    for state, kitchen in ((_standard(), True), (_standard(EIGHT_TO_LB, ball_in_hand="anywhere"), False)):
        mask = view.mask(state)
        assert mask.any()
        placed = set()
        for i in np.flatnonzero(mask)[::7]:
            a = view.to_action(int(i), state)
            assert isinstance(a, Action) and a.cue is not None and a.pocket is None
            assert rules.placement_problem(state, a.cue) is None  # a legal placement
            assert not kitchen or a.cue[1] <= HEAD_STRING
            placed.add(a.cue)
            prepared, _ = rules.prepare(state, a, clip=False)  # the ruleset takes it as it is
            assert prepared.position("cue") == pytest.approx(a.cue)
        assert len(placed) > 1  # each slot places for its own shot
    # Ball in hand anywhere: the 1 (an open table's solid, seat 0's slot 0) straight into lb from behind it.
    state = _standard({"cue": (0.5, 1.0), "1": (0.3, 0.3), "9": (0.8, 1.5), "8": (0.3, 1.8)}, ball_in_hand="anywhere")
    lb = POCKET_IDS.index("lb")
    slot = (0 * 6 + lb) * 3 + 1
    a = view.to_action(slot, state)
    ghost = ghost_ball(state.position("1"), np.array(POCKETS["lb"]))
    assert aim_phi(np.array(a.cue), ghost) == pytest.approx(a.phi)
    assert view.candidates.features(state, rules)[slot, 1] < 0.01  # a straight shot from the placement
    # On the 8 (seat 0's solids cleared): no placement, the slot's pocket is the call.
    on_eight = TableState.from_layout({"cue": (0.5, 0.5), "8": (0.5, 1.0), "9": (0.3, 1.5)},
                                      groups=(Group.SOLID, Group.STRIPE), rules="standard")
    assert rules.constraints(on_eight).call_required
    for i in np.flatnonzero(view.mask(on_eight)):
        a = view.to_action(int(i), on_eight)
        assert a.cue is None and a.pocket == POCKET_IDS[(int(i) // 3) % 6]
    classroom = LearnerView("canonical", "discrete").to_action(0, TableState.from_layout(EIGHT_TO_LB))
    assert isinstance(classroom, np.ndarray) and classroom.shape == (5,)  # the classroom's action as before


def test_unit_actions_under_standard_rules_carry_the_placement_and_the_call():
    from pool_marl.table_state import HEAD_STRING, POCKET_IDS

    view = LearnerView("canonical", "unit", rules="standard")
    assert view.action_space().shape == (8,)
    rack = _standard()
    area = view.rules.constraints(rack).area
    a = view.to_action(np.array([-1, -1, -1, -1, -1, -1, 1, 1], np.float32), rack)
    assert np.allclose(a.to_array(), LOW) and a.cue == pytest.approx((area.x0, HEAD_STRING)) and a.pocket is None
    on_eight = TableState.from_layout({"cue": (0.5, 0.5), "8": (0.5, 1.0), "9": (0.3, 1.5)},
                                      groups=(Group.SOLID, Group.STRIPE), rules="standard")
    calls = [view.to_action(np.array([0, 0, 0, 0, 0, 0, 0, u]), on_eight) for u in (-1, -0.5, 0.01, 1)]
    assert [c.pocket for c in calls] == [POCKET_IDS[0], POCKET_IDS[1], POCKET_IDS[3], POCKET_IDS[5]]
    assert all(c.cue is None for c in calls)  # no ball in hand: no placement
    with pytest.raises(ValueError, match="8 finite numbers"):
        view.to_action(np.zeros(5), rack)
    env = SingleAgentEnv(agents.make("random", seed=0, rules="standard"), seat=0, observation="canonical",
                         actions="unit", rules="standard", noise=False)
    env.reset(seed=0)
    env.step(np.array([1, 0, 0, 0, 0, 0, -1, 0], np.float32))  # the break from the kitchen's head-string edge
    shot = env.game.infos["player_0"]["shot"]
    assert shot["break"] and shot["placed"][1] <= HEAD_STRING
