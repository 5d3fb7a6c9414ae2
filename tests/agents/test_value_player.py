"""The learned-value player's parts: the table's pot lines, the network, its weights file
and the player directory."""

from __future__ import annotations

import json

import numpy as np
import pytest

import agents
from agents.table_features import LINE_COLUMNS, N_GLOBAL, N_LINE, POCKET_IDS, TableFeatures, table_features
from agents.value_net import PARAMS, check_params, forward, init_params, load, logit_one, save, stack
from agents.value_player import KIND, WEIGHTS, LearnedValue
from evaluation.game import play_game
from pool_marl.records import SCHEMA_VERSION
from pool_marl.rules import get_ruleset
from pool_marl.table_state import TABLE, Group, TableState

RULES = get_ruleset("classroom")
COL = {c: i for i, c in enumerate(LINE_COLUMNS)}


def _table(layout: dict, **kw) -> TableState:
    return TableState.from_layout(layout, **kw)


def test_a_ball_on_the_path_blocks_only_the_lines_it_lies_on():
    open_ = _table({"cue": (0.5, 0.5), "1": (0.5, 1.0), "9": (0.2, 1.8)})
    blocked = _table({"cue": (0.5, 0.5), "1": (0.5, 1.0), "9": (0.5, 0.75)})
    a, b = table_features(open_, RULES), table_features(blocked, RULES)
    assert a.mine.shape == (6, N_LINE)  # one legal target (the 1), six pockets
    assert a.mine[:, COL["cue_blocked"]].sum() == 0
    # the 9 halfway between the cue ball and the 1 blocks the cue ball's path to the
    # ghost ball of every pocket the 1 is cut into from in front
    assert b.mine[:, COL["cue_blocked"]].sum() >= 1
    assert (b.mine[:, COL["cue_clear"]] <= a.mine[:, COL["cue_clear"]]).all()
    # the shooter's lines are the 1's, the other seat's the 9's
    assert a.theirs.shape == (6, N_LINE) and a.theirs[:, COL["eight"]].sum() == 0


def test_lines_are_the_same_in_the_mirror_image():
    rng = np.random.default_rng(3)
    xy = {b: (float(rng.uniform(0.1, TABLE.w - 0.1)), float(rng.uniform(0.1, TABLE.l - 0.1)))
          for b in ("cue", "1", "2", "8", "10")}
    mirrored = {b: (TABLE.w - x, y) for b, (x, y) in xy.items()}
    for layout in (xy, mirrored):
        TableState.from_layout(layout)
    a, b = table_features(_table(xy), RULES), table_features(_table(mirrored), RULES)
    key = lambda m: np.array(sorted(map(tuple, np.round(m, 9))))  # noqa: E731 - pockets swap sides
    assert np.array_equal(key(a.mine), key(b.mine)) and np.array_equal(key(a.theirs), key(b.theirs))
    assert np.array_equal(a.globals, b.globals)


def test_globals_count_the_pots_each_seat_needs():
    s = _table({"cue": (0.5, 0.5), "1": (0.5, 1.0), "2": (0.3, 1.0), "9": (0.2, 1.8), "8": (0.6, 1.5)}, shooter=1)
    g = table_features(s, RULES).globals
    assert g.shape == (N_GLOBAL,)
    assert g[1] == 1 and g[:8].sum() == 1  # the shooter (stripes): the 9, then the 8
    assert g[8 + 2] == 1 and g[8:16].sum() == 1  # the other seat: the 1, the 2, the 8
    cleared = table_features(_table({"cue": (0.5, 0.5), "9": (0.2, 1.8), "8": (0.6, 1.5)}), RULES)
    assert cleared.mine.shape == (6, N_LINE) and cleared.mine[:, COL["eight"]].all()


def _random_tables(rng, n):
    return [TableFeatures(rng.normal(size=(int(rng.integers(0, 13)), N_LINE)),
                          rng.normal(size=(int(rng.integers(1, 9)), N_LINE)), rng.normal(size=N_GLOBAL))
            for _ in range(n)]


def test_one_table_path_equals_the_batch():
    rng = np.random.default_rng(0)
    tables = _random_tables(rng, 9)
    p = init_params(rng, 5, 7)
    batch = forward(p, stack(tables))[0]
    one = np.array([logit_one(p, t) for t in tables])
    assert np.allclose(batch, one, rtol=1e-12, atol=1e-12)


def test_weights_file_round_trip_and_refusals(tmp_path):
    p = init_params(np.random.default_rng(1))
    save(tmp_path / "w.npz", p)
    q = load(tmp_path / "w.npz")
    assert all(np.array_equal(p[k], q[k]) for k in PARAMS)
    bad = dict(p, W2=p["W2"][:-1])
    with pytest.raises(ValueError, match="W2 has shape"):
        check_params(bad)
    with pytest.raises(ValueError, match="not finite"):
        check_params(dict(p, b2=np.full_like(p["b2"], np.nan)))
    np.savez(tmp_path / "other.npz", **p, line_columns=np.array(["x"]), global_columns=np.array(["y"]))
    with pytest.raises(ValueError, match="line_columns differ"):
        load(tmp_path / "other.npz")
    (tmp_path / "cut.npz").write_bytes((tmp_path / "w.npz").read_bytes()[:200])
    with pytest.raises(ValueError, match="not a weights file"):
        load(tmp_path / "cut.npz")


def _checkpoint(folder, params=None, **search):
    folder.mkdir()
    save(folder / WEIGHTS, params or init_params(np.random.default_rng(2)))
    (folder / "player.json").write_text(json.dumps({"schema_version": SCHEMA_VERSION, "player": KIND,
                                                    "params": search}))
    return folder


def test_a_checkpoint_plays_a_game(tmp_path):
    folder = _checkpoint(tmp_path / "value", budget=40.0)
    player = agents.make(str(folder), seed=0)
    record = play_game((player, agents.make("random", seed=1)), seed=5)
    assert record.end is not None and record.forfeit is None and record.shots


def test_a_broken_checkpoint_is_refused_before_a_game(tmp_path):
    folder = _checkpoint(tmp_path / "value")
    (folder / WEIGHTS).write_bytes(b"not numpy")
    with pytest.raises(ValueError, match="broken checkpoint"):
        agents.resolve(str(folder))


def test_ball_in_hand_is_valued_at_the_best_spot():
    rules = get_ruleset("standard")
    value = LearnedValue(rules, init_params(np.random.default_rng(4)))
    s = TableState.from_layout({"cue": (0.5, 0.5), "1": (0.5, 1.0), "9": (0.2, 1.8), "8": (0.6, 1.5)},
                               groups=(Group.SOLID, Group.STRIPE), ball_in_hand="anywhere", rules="standard")
    from agents.position import SPOT_GRID

    spots = [rules.place_cue(s, xy, clip=False) for xy in rules.placement_grid(s, *SPOT_GRID)]
    assert value(s) == pytest.approx(max(value.chances(spots)), abs=0) and len(spots) > 1
    assert len(POCKET_IDS) == 6
