"""A match: N games (a multiple of 4) between two players under the course rotation.

``play_match`` plays the games on a :class:`~evaluation.runner.Runner`, appends each
finished game to ``OUT/games.jsonl`` and writes ``summary.md``, ``summary.json`` and
``winrate.png`` next to it. Calling it again with the same output folder resumes: only
games not yet recorded are played, and the result is the same as one run. With an
:class:`~evaluation.sprt.Sprt`, no new game starts once the test is decided (the games
already being played finish and are recorded; the decision is over every recorded
pair, so a rerun of a decided folder plays nothing). The test is saved in
``match.json`` (``"sprt": {"elo0", "elo1", "alpha", "beta"}``), so a resumed match
continues the same test: resuming without one continues the saved test, and resuming
with another (or with one where the match had none) is refused.
:func:`drive` is the loop a match and a league share.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import attrs

from evaluation import records as rec_io
from evaluation.config import MATCH_CONFIG, GameTask, MatchConfig, PlayerSpec, prepare
from evaluation.interrupt import Interrupted, deferred, first_only
from evaluation.progress import Progress
from evaluation.report import write_match_summary
from evaluation.results import MatchResult, match_result
from evaluation.runner import Runner
from evaluation.sprt import Sprt, SprtStatus, pair_counts
from evaluation.settings import GameSettings
from evaluation.stats import Tally
from pool_marl.records import GameRecord

OnGame = Callable[[GameRecord], None]
SPRT_KEY = "sprt"
"""The key of ``match.json`` that holds a match's sequential test."""


def _text(test: Sprt | None) -> str:
    return "no --sprt" if test is None else (f"--sprt {test.elo0:g},{test.elo1:g} --alpha {test.alpha:g} "
                                              f"--beta {test.beta:g}")


def resumed_sprt(out: Path | None, sprt: Sprt | None) -> Sprt | None:
    """The test of a match in ``out``: the saved one when resuming (``sprt`` None, or
    equal to it), else ``sprt``.

    Raises:
        ValueError: one line, when ``out`` holds a match run with another test (or with
            none, while ``sprt`` is given), or a saved test that is not one.
    """
    path = None if out is None else out / MATCH_CONFIG
    if path is None or not path.is_file():
        return sprt
    saved = json.loads(path.read_text()).get(SPRT_KEY)  # a match config: prepare() has read it
    if saved is not None:
        try:
            saved = Sprt(*(float(saved[k]) for k in ("elo0", "elo1", "alpha", "beta")))
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"{path}: {SPRT_KEY}: not a sequential test ({type(e).__name__}: {e})") from None
    if sprt is None or sprt == saved:
        return saved
    raise ValueError(f"out: {out} holds a match run with {_text(saved)}, not {_text(sprt)}; "
                     "resume with the same test (or without --sprt), or use another folder")


class MatchSession:
    """One match's folder while it is played: its config, records and writer.

    Opening it writes the config (the run was checked by
    :func:`evaluation.config.prepare` before) and reads the records already there.
    """

    def __init__(self, config: MatchConfig, out: str | Path | None, key: str = "", sprt: Sprt | None = None):
        self.out = None if out is None else Path(out)
        self.sprt = sprt
        self._scores: dict[int, float] = {}  # agent 0's score per game, for the SPRT
        self.key = key or (str(self.out) if self.out else "match")
        self.config = config
        self.records: dict[int, GameRecord] = {}
        self._writer: rec_io.RecordWriter | None = None
        if self.out is not None:
            self._writer = rec_io.RecordWriter(self.out / rec_io.RECORDS)  # first: another run there stops us
            saved = config.to_dict() if sprt is None else {**config.to_dict(), SPRT_KEY: sprt.to_dict()}
            rec_io.write_json(self.out / MATCH_CONFIG, saved)
            recorded = rec_io.read_records(self.out / rec_io.RECORDS, config)
            done = rec_io.unique_by_game(recorded)
            self.records = {i: r for i, r in done.items() if i < config.games}
        self._tally = Tally()  # agent 0's, for the progress line (kept up as games finish)
        for r in self.records.values():
            self._count(r)

    def _count(self, record: GameRecord) -> None:
        score = record.score(record.seat_of(self.config.labels[0]))
        self._tally = self._tally.add(score)
        self._scores[record.index] = score

    @property
    def sprt_status(self) -> SprtStatus | None:
        """The sequential test over the recorded pairs (None without a test)."""
        return None if self.sprt is None else self.sprt.status(pair_counts(self._scores))

    def pending(self) -> Any:
        """The games still to play, built lazily; none once the SPRT is decided (player
        processes' logs go to ``OUT/logs``)."""
        for task in self.config.tasks(self.key, skip=frozenset(self.records)):
            status = self.sprt_status
            if status is not None and status.decision is not None:
                return
            yield task if self.out is None else attrs.evolve(task, log_dir=str(self.out / "logs"))

    def add(self, record: GameRecord) -> None:
        i = record.index
        if i in self.records:
            return
        with deferred():  # on disk and counted, or neither
            if self._writer is not None:
                self._writer.write(record)
            self.records[i] = record
            self._count(record)

    def running_status(self) -> str:
        t = self._tally
        if not t.games:
            return ""
        lo, hi = t.interval
        status = self.sprt_status
        return (f"{self.config.labels[0]} {100 * t.win_rate:.0f}% [{100 * lo:.0f}-{100 * hi:.0f}]"
                + ("" if status is None else f" {status.short()}"))

    def pair_status(self) -> str:
        """Which pair a league's progress line is about, its games so far and its running
        win rate."""
        return f"({' vs '.join(self.config.labels)}: {len(self.records)}/{self.config.games} {self.running_status()})"

    def result(self) -> MatchResult:
        return attrs.evolve(match_result(self.config, list(self.records.values()), self.out), sprt=self.sprt_status)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None


def drive(sessions: Sequence[MatchSession], runner: Runner, *, title: str, out: Path | None,
          progress: bool = False, on_game: OnGame | None = None) -> None:
    """Play every session's missing games on ``runner``, recording each as it finishes.

    Raises:
        Interrupted: on Ctrl-C (after the workers stopped and the records were closed;
            further Ctrl-C presses are ignored meanwhile, see :mod:`evaluation.interrupt`).
    """
    by_key = {s.key: s for s in sessions}
    total = sum(s.config.games for s in sessions)
    with first_only():
        try:
            with Progress(total, sum(len(s.records) for s in sessions), title=title, enabled=progress) as bar:
                def on_record(task: GameTask, record: GameRecord) -> None:
                    session = by_key[task.key]
                    session.add(record)
                    bar.advance(session.running_status() if len(sessions) == 1 else session.pair_status())
                    if on_game is not None:
                        on_game(record)

                runner.run(itertools.chain.from_iterable(s.pending() for s in sessions), on_record)
        except KeyboardInterrupt:
            raise Interrupted(sum(len(s.records) for s in sessions), out) from None
        finally:
            for s in sessions:
                s.close()


def play_match(
    agent_a: str | PlayerSpec | Any,
    agent_b: str | PlayerSpec | Any,
    *,
    games: int = 120,
    seed: int | None = None,
    out: str | Path | None = None,
    settings: GameSettings | None = None,
    runner: Runner | None = None,
    progress: bool = False,
    on_game: OnGame | None = None,
    sprt: Sprt | None = None,
) -> MatchResult:
    """Play (or resume) a match of ``games`` games between two players.

    Args:
        agent_a, agent_b: registry names, ``module:Class`` paths, player directories,
            :class:`PlayerSpec` or in-memory players (an object with ``act``, or a
            callable; each game plays a fresh copy; picklable for a process pool).
        games: a positive multiple of 4 (the rotation).
        seed: the match seed (None: the stored one when resuming, else a fresh one).
        out: folder for ``games.jsonl``, ``match.json`` and the summaries; None keeps
            the records in memory only (no resume).
        settings: how the games are played (default ``GameSettings()``).
        runner: where they are played (default ``Runner()``: guarded worker
            processes, one per core).
        progress: show a progress bar / progress lines on stderr.
        on_game: called with each newly finished record (in this process).
        sprt: a sequential test of agent 0 against agent 1: the match stops starting
            games once it is decided (``games`` is then the most it plays); the result's
            ``sprt`` says where it stands. Saved in ``match.json``: when resuming, None
            continues the saved test, and any other test is refused (see
            :func:`resumed_sprt`).

    Everything (players, games, settings, the folder and what it holds) is checked
    before anything is written; see :func:`evaluation.config.prepare`.

    Returns:
        The :class:`MatchResult` over every recorded game of the match.
    """
    config = prepare("match", [agent_a, agent_b], games, seed, settings or GameSettings(), out)
    out = None if out is None else Path(out)
    sprt = resumed_sprt(out, sprt)
    session = MatchSession(config, out, sprt=sprt)
    drive([session], runner or Runner(), title=" vs ".join(config.labels), out=out, progress=progress,
          on_game=on_game)
    result = session.result()
    if out is not None:
        write_match_summary(out, result)
    return result
