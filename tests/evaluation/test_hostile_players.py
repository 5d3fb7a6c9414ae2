"""A player cannot end the match: ``sys.exit``, ``os._exit``, ``KeyboardInterrupt``, a
killed worker or a decision stuck in native code each forfeit that game, with the reason
in the record and the summary; the match finishes, with 1 worker as with 2, and a rerun
on the same folder does not die on the same game again."""

from __future__ import annotations

import re
import signal

import pytest
from arena_helpers import SMALL, SMALL_SETTINGS, NativeFor

import agents
import evaluation
from evaluation import GameSettings, Runner, deadline
from evaluation.cli import main
from evaluation.game import play_game
from pool_marl.config import GameConfig

CASES = {
    # spec: (forfeit kind, text in the reason)
    "arena_helpers:SysExit": ("error", "SystemExit: 0 at "),
    "arena_helpers:RaisesKeyboardInterrupt": ("error", "KeyboardInterrupt"),
    "arena_helpers:TakesCtrlC": ("error", "KeyboardInterrupt"),
    "arena_helpers:OsExit": ("crash", "during the decision after"),
    "arena_helpers:KillsItself": ("crash", "killed by SIGKILL"),
}


def _check(res, spec, kind, text):
    assert len(res.records) == 4
    bad = res.stats.agents[0]
    assert bad.forfeits == {kind: 4} and bad.overall.losses == 4
    for r in res.records:
        f = r.forfeit
        assert r.end == "forfeit" and f.kind == kind and text in f.reason, f
        assert r.players[f.seat] == spec and r.winner != f.seat


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("spec", sorted(CASES))
def test_a_player_cannot_end_the_match(tmp_path, spec, workers):
    kind, text = CASES[spec]
    res = evaluation.play_match(spec, "random", games=4, seed=2, out=tmp_path, settings=SMALL_SETTINGS,
                                runner=Runner(workers=workers))
    _check(res, spec, kind, text)
    assert text.split(" at ")[0].split(" after")[0] in (tmp_path / "summary.md").read_text()  # the reason, in the summary
    if workers == 1:  # the rerun extends the match, it does not die on the same games
        again = evaluation.play_match(spec, "random", games=8, seed=2, out=tmp_path, settings=SMALL_SETTINGS,
                                      runner=Runner(workers=workers))
        assert len(again.records) == 8 and again.records[:4] == res.records


def test_sys_exit_player_on_the_command_line(tmp_path, capsys):
    rc = main(["match", "arena_helpers:SysExit", "random", "--games", "4", "--workers", "1", "--seed", "1",
               "--out", str(tmp_path), "--layout", '{"cue": [0.5, 0.5], "1": [0.5, 1.2], "8": [0.7, 1.6]}',
               "--no-progress"])
    assert rc == 0
    out = capsys.readouterr().out
    assert "| arena_helpers:SysExit | 4 | 0 | 0 | 4 |" in out and "SystemExit" in out
    assert len((tmp_path / "games.jsonl").read_text().splitlines()) == 4


def test_in_this_process_keyboard_interrupt_is_the_users():
    # Where SIGINT is not ignored (this process: the serial backend, a notebook), a
    # KeyboardInterrupt may be the user's Ctrl-C: it ends the run instead of the game.
    # (Set here: a test run started as a background job inherits SIGINT ignored.)
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            play_game((agents.make("arena_helpers:RaisesKeyboardInterrupt"), agents.make("random")), 3,
                      SMALL_SETTINGS)
    finally:
        signal.signal(signal.SIGINT, before)
    r = play_game((agents.make("arena_helpers:SysExit"), agents.make("random")), 3, SMALL_SETTINGS)
    assert r.forfeit.kind == "error" and "SystemExit" in r.forfeit.reason


def test_native_overrun_states_the_real_time():
    # The alarm reaches a native call only when it returns: the forfeit says how long
    # the decision really took, not the limit.
    player = NativeFor(iterations=4_000_000)
    r = play_game((player, agents.make("random")), 5, GameSettings(GameConfig(layout=SMALL), decision_timeout=0.25))
    assert player.native_seconds > 0.25
    f = r.forfeit
    assert f.kind == "timeout" and "over the 0.25 s limit" in f.reason and f.shot == 0
    took = float(re.search(r"took ([0-9.e+-]+) s", f.reason).group(1))
    assert took >= 0.99 * player.native_seconds


@pytest.mark.parametrize("workers", [1, 2])
def test_native_stall_is_ended_by_the_watchdog(monkeypatch, workers):
    # A decision that never returns to Python (minutes of native code) is ended at the
    # limit plus the grace, with one worker as with two; the reason gives the elapsed time.
    monkeypatch.setattr(deadline, "STALL_GRACE", 1.0)
    res = evaluation.play_match("arena_helpers:NativeStaller", "random", games=4, seed=8,
                                runner=Runner(workers=workers),
                                settings=GameSettings(GameConfig(layout=SMALL), decision_timeout=0.5))
    assert len(res.records) == 4
    stalls = [r.forfeit for r in res.records if r.forfeit and r.forfeit.shots_lost]
    assert stalls, [r.forfeit for r in res.records]
    for f in stalls:
        assert f.kind == "timeout" and "stuck outside Python" in f.reason and "arena_helpers.py" in f.reason
        ended = float(re.search(r"ended after ([0-9.e+-]+) s", f.reason).group(1))
        assert ended >= 1.5 and "(limit 0.5 s + 1 s grace)" in f.reason
