"""``pool-arena match --sprt``: the match stops starting games once the test is decided,
says so in the progress line and the summary, and a rerun of the folder plays nothing."""

from __future__ import annotations

import json

from evaluation import Runner
from evaluation.cli import main
from evaluation.config import PlayerSpec
from evaluation.match import play_match
from evaluation.sprt import Sprt, pair_counts

LOSER = PlayerSpec("arena_helpers:Crasher", {"crash_at": 0}, "loser")  # forfeits its first decision
TEST = Sprt(0, 100, alpha=0.2, beta=0.2)


def _scores(records):
    return {r.index: r.score(r.seat_of("loser")) for r in records}


def test_the_match_stops_once_decided_and_a_rerun_plays_nothing(tmp_path, capsys):
    out = tmp_path / "m"
    result = play_match(LOSER, "random", games=40, seed=3, out=out, sprt=TEST, runner=Runner(workers=1))
    status = result.sprt
    assert status.decision == "H0"
    n = len(result.records)
    assert n == status.games < 40  # one worker: no game was running when it was decided
    before = _scores(result.records[:-2])  # one pair less: still undecided
    assert TEST.status(pair_counts(before)).decision is None
    summary = (out / "summary.md").read_text()
    assert f"SPRT [0, 100] accepted H0 after {n} games (LLR {status.llr:.2f}, bounds [-1.39, 1.39])" in summary
    assert json.loads((out / "summary.json").read_text())["sprt"]["decision"] == "H0"

    again = play_match(LOSER, "random", games=40, out=out, sprt=TEST, runner=Runner(workers=1))
    assert len(again.records) == n and again.sprt == status
    assert len((out / "games.jsonl").read_text().splitlines()) == n


def test_running_games_finish_and_are_recorded(tmp_path):
    """Two workers: the game running when the test is decided is kept."""
    result = play_match(LOSER, "random", games=40, seed=3, out=tmp_path / "m", sprt=TEST, runner=Runner(workers=2))
    assert result.sprt.decision == "H0"
    assert result.sprt.games <= len(result.records) <= result.sprt.games + 2
    assert len((tmp_path / "m" / "games.jsonl").read_text().splitlines()) == len(result.records)


def test_cli_sprt_progress_and_summary(tmp_path, capsys):
    args = ["match", "arena_helpers:Crasher", "random", "--games", "40", "--seed", "3", "--workers", "1",
            "--sprt=-100,0", "--alpha", "0.2", "--beta", "0.2", "--out", str(tmp_path / "m")]
    assert main(args) == 0
    cap = capsys.readouterr()
    assert "SPRT [-100, 0] accepted H" in cap.out
    assert "LLR " in cap.err  # the progress line
    assert main(args) == 0  # the rerun: decided, nothing played
    assert "SPRT [-100, 0] accepted H" in capsys.readouterr().out


def test_cli_refuses_a_bad_sprt_in_one_line(tmp_path, capsys):
    for bad in (["--sprt", "100,0"], ["--sprt", "x"], ["--sprt", "0,100", "--alpha", "0.7"], ["--beta", "0.1"]):
        assert main(["match", "random", "random", "--out", str(tmp_path / "m"), *bad]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("pool-arena: ")
    assert not (tmp_path / "m").exists()


def test_the_test_is_saved_and_a_resume_continues_it(tmp_path):
    whole = play_match(LOSER, "random", games=40, seed=3, out=tmp_path / "whole", sprt=TEST, runner=Runner(workers=1))
    n = whole.sprt.games
    assert n > 4
    out = tmp_path / "m"
    first = play_match(LOSER, "random", games=4, seed=3, out=out, sprt=TEST, runner=Runner(workers=1))
    assert first.sprt.decision is None
    assert json.loads((out / "match.json").read_text())["sprt"] == {"elo0": 0, "elo1": 100, "alpha": 0.2, "beta": 0.2}
    resumed = play_match(LOSER, "random", games=40, out=out, runner=Runner(workers=1))  # no test given
    assert resumed.sprt == whole.sprt and len(resumed.records) == n


def test_cli_refuses_to_resume_with_another_test_in_one_line(tmp_path, capsys):
    out = str(tmp_path / "m")
    base = ["match", "arena_helpers:Crasher", "random", "--seed", "3", "--workers", "1", "--out", out]
    assert main([*base, "--games", "4", "--sprt", "0,100", "--alpha", "0.2", "--beta", "0.2"]) == 0
    capsys.readouterr()
    saved = {f: (tmp_path / "m" / f).read_text() for f in ("match.json", "games.jsonl")}
    for other in (["--sprt", "0,200", "--alpha", "0.2", "--beta", "0.2"], ["--sprt", "0,100"]):
        assert main([*base, "--games", "40", *other]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "holds a match run with --sprt 0,100 --alpha 0.2 --beta 0.2, not --sprt 0," in err[0]
    assert {f: (tmp_path / "m" / f).read_text() for f in saved} == saved
    fixed = str(tmp_path / "fixed")
    assert main(["match", "random", "random", "--games", "4", "--seed", "1", "--out", fixed, "--no-progress",
                 "--layout", '{"cue": [0.5, 0.5], "8": [0.5, 1.2]}']) == 0
    capsys.readouterr()
    assert main(["match", "random", "random", "--games", "4", "--out", fixed, "--sprt", "0,100", "--no-progress",
                 "--layout", '{"cue": [0.5, 0.5], "8": [0.5, 1.2]}']) == 2
    assert "holds a match run with no --sprt, not --sprt 0,100" in capsys.readouterr().err
    assert main([*base, "--games", "40"]) == 0  # without --sprt: the saved test goes on
    assert "SPRT [0, 100] accepted H0" in capsys.readouterr().out


def test_migrate_keeps_the_saved_test(tmp_path):
    from evaluation.migrate import migrate

    out = tmp_path / "m"
    play_match(LOSER, "random", games=4, seed=3, out=out, sprt=TEST, runner=Runner(workers=1))
    config = json.loads((out / "match.json").read_text())
    del config["schema_version"]  # an older folder's form
    (out / "match.json").write_text(json.dumps(config))
    migrate(out)
    assert json.loads((out / "match.json").read_text())["sprt"] == TEST.to_dict()
