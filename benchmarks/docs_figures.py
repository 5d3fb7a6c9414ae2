"""Every seeded figure and every time the README and docs quote, measured again on this
machine and printed beside the text's.

    uv run python benchmarks/docs_figures.py                 # the quick set (a few minutes)
    uv run python benchmarks/docs_figures.py --long          # also the long timings (about 40 min)
    uv run python benchmarks/docs_figures.py --list          # what it measures, and the times it does not
    uv run python benchmarks/docs_figures.py --out runs/docs_figures.md   # the recorded one: benchmarks/results/

A figure is *portable* when no float feeds it (a count of tests, a record read back); it is *machine-dependent* when a seeded game feeds it: the
players' float paths go through numpy's CPU-dispatched vector math and BLAS, and the
shot's through the C library's math (docs/environment.md, "Same seed, same game"), so it holds on the kind of machine
that wrote it; and a *time* when it depends on the machine and its load. Portable figures must be equal;
machine-dependent ones are equal on the machine that wrote them; times are compared
within a factor of 1.5. The exit code is 1 when a portable figure differs.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
PORTABLE, MACHINE, TIME = "portable", "machine-dependent", "time"


@dataclass(frozen=True)
class Run:
    out: str
    cpu_s: float
    wall_s: float


def run(args: list[str], env: dict[str, str] | None = None, cwd: Path = ROOT) -> Run:
    """Run a command to its end; its output and the CPU (user + system) of it and its
    children, from the kernel's accounting of this process's waited-for children."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(args, cwd=cwd, env={**os.environ, **(env or {})}, capture_output=True, text=True,
                       stdin=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed (rc {p.returncode}):\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return Run(p.stdout + p.stderr, cpu, wall)


def arena(*args: str) -> Run:
    return run([str(BIN / "pool-arena"), *args])


def python(*args: str, env: dict[str, str] | None = None) -> Run:
    return run([sys.executable, *args], env=env)


@functools.cache
def scratch() -> Path:
    return Path(tempfile.mkdtemp(prefix="docs-figures-"))


# -- the measurements (each runs once, however many figures read it) ----------------------

@functools.cache
def cold_jit() -> Run:
    """The first shot of a fresh environment: numba's cache in an empty folder, so
    pooltool and our event loop compile as on a fresh install."""
    code = "from pool_marl import Action, simulate, get_ruleset; import numpy as np; " \
           "simulate(get_ruleset('classroom').initial_state(np.random.default_rng(0), {}), Action(8.0, 90.0))"
    return python("-c", code, env={"NUMBA_CACHE_DIR": str(scratch() / "numba")})


@functools.cache
def play_seed_7() -> Run:
    arena("play", "--random")  # warm: the figure is the game, not the first compilation
    return arena("play", "--seed", "7")


@functools.cache
def collected_tests() -> Run:
    return run([str(BIN / "pytest"), "--collect-only", "-q", "-p", "no:cacheprovider"])


@functools.cache
def env_overhead() -> Run:
    return python("benchmarks/env_overhead.py", "--rules", "classroom", "--games", "8", "--seed", "0", "--warmup", "1",
                  "--out", str(scratch() / "env_overhead.md"))


@functools.cache
def learned_vs_random() -> Run:
    out = scratch() / "learned_vs_random"
    arena("match", "training/checkpoints/ppo_pot", "random", "--games", "40", "--seed", "196518968",
          "--out", str(out))
    return Run((out / "summary.md").read_text(), 0.0, 0.0)


@functools.cache
def demo_replay() -> Run:
    out = scratch() / "demo"
    r = arena("match", "random", "random", "--games", "4", "--seed", "7", "--workers", "1", "--out", str(out))
    first = next(g for g in map(json.loads, (out / "games.jsonl").read_text().splitlines()) if g["meta"]["game"] == 0)
    return Run(str(len(first["shots"])), r.cpu_s, r.wall_s)


@functools.cache
def readme_evaluation() -> Run:
    """The README's five evaluation commands at ``--games 4`` (its "How long" sentence)."""
    text = (ROOT / "README.md").read_text()
    block = text[text.index("<!-- section:evaluation -->"):text.index("<!-- /section:evaluation -->")]
    block = block[block.index("```bash"):]
    cmds = [ln.split("#")[0].strip() for ln in block[:block.index("```", 7)].splitlines() if ln.startswith("uv run")]
    t0, cpu = time.perf_counter(), 0.0
    for c in cmds:
        args = re.sub(r"--games \d+", "--games 4", c).split()[3:]  # after "uv run pool-arena"
        args = [str(scratch() / a) if a.startswith(("results/", "league/", "runs/")) else a for a in args]
        cpu += arena(*args).cpu_s
    return Run(f"{len(cmds)} commands", cpu, time.perf_counter() - t0)


# -- the figures --------------------------------------------------------------------------

def find(pattern: str, text: str) -> str:
    m = re.search(pattern, text)
    if not m:
        raise LookupError(f"not found: {pattern!r}")
    return m.group(1)


@dataclass(frozen=True)
class Figure:
    """A figure in a document: where (``doc``, a regex whose group 1 is the figure as
    the text says it), what it is, how it is measured again and how it compares."""

    what: str
    doc: str
    pattern: str
    measure: Callable[[], str]
    kind: str
    why: str = ""
    long: bool = False


def minutes(s: float) -> str:
    return f"{s / 60:.0f}"


FIGURES = [
    Figure("first simulation in a fresh environment, CPU s", "README.md", r"numba: (\d+) s of CPU",
           lambda: f"{cold_jit().cpu_s:.0f}", TIME),
    Figure("first simulation in a fresh environment, CPU s", "DEVELOPERS.md", r"environment \(about (\d+) s of CPU",
           lambda: f"{cold_jit().cpu_s:.0f}", TIME),
    Figure("`pool-arena play --seed 7`: shots", "README.md", r"The game\s+above then played (\d+) shots",
           lambda: find(r"after (\d+) shots", play_seed_7().out), MACHINE,
           "NewAgent and BasicAgentPro decide through numpy's vector math"),
    Figure("`pool-arena play --seed 7`: CPU s", "README.md", r"played \d+ shots in (\d+) s of CPU",
           lambda: f"{play_seed_7().cpu_s:.0f}", TIME),
    Figure("tests in the default run", "README.md", r"the test run is (\d+) tests",
           lambda: find(r"(\d+)(?:/\d+)? tests? collected", collected_tests().out), PORTABLE),
    Figure("env_overhead.py, classroom, 8 games seed 0: shots", "benchmarks/results/env_overhead.md",
           r"noise on\) \| (\d+) in 8 games", lambda: find(r"noise on\) \| (\d+) in 8 games", env_overhead().out), MACHINE,
           "a seeded game: the shot's floats follow the C library's math functions"),
    Figure("learned player vs random, 40 games: won-drawn-lost", "docs/training.md",
           r"vs `random`, 40 \(course rotation\) \| [^|]*\((\d+-\d+-\d+)\)",
           lambda: "-".join(re.search(r"\| training/checkpoints/ppo_pot \| \d+ \| (\d+) \| (\d+) \| (\d+) \|",
                                      learned_vs_random().out).groups()), MACHINE,
           "the learned player's network runs on numpy's vector math (tanh) and BLAS"),
    Figure("replay demo, game 0: shots", "docs/rendering.md", r"Game 0 of that demo \((\d+) shots\)",
           lambda: demo_replay().out, MACHINE, "a seeded game: the shot's floats follow the C library's math functions"),
    Figure("the README's evaluation commands at --games 4, min", "README.md",
           r"these commands with `--games 4` each \([^)]*\) took (\d+) min",
           lambda: minutes(readme_evaluation().wall_s), TIME, long=True),
]


@dataclass(frozen=True)
class Unmeasured:
    """A time the docs quote that this script does not measure again, and why (where
    the text says it, as for :class:`Figure`)."""

    what: str
    doc: str
    pattern: str
    why: str


HOURS = "hours of matches on the shared machine (the recorded result folder holds the run)"
UNMEASURED = [
    Unmeasured("compiled shot's speed-up over stock pooltool", "README.md", r"(\d+x) faster on full-rack breaks",
               "benchmarks/pooltool_speedup.py interleaves stock and compiled runs for minutes; its result file "
               "records the run"),
    Unmeasured("NewAgent vs BasicAgentPro, games an hour", "README.md", r"played (\d+) games an hour", HOURS),
    Unmeasured("the champion's median decision time a game", "README.md", r"median (\d+-\d+) s of decisions", HOURS),
    Unmeasured("zygote fork, s a player and game", "README.md", r"about (\S+) s a player and game",
               "benchmarks/referee_overhead.py plays matches twice (forked and fresh players)"),
    Unmeasured("two-node Ray cluster, s", "README.md", r"The cluster took (\d+) s",
               "needs the ray extra and starts a cluster (benchmarks/ray_cluster.sh)"),
    Unmeasured("PPO training of the shipped player, min", "README.md", r"40,000 shots \((\d+) minutes",
               "needs the rl extra and trains for half an hour"),
    Unmeasured("uv sync --extra rllib from an empty cache, s", "README.md", r"\((\d+) s here from an empty cache",
               "downloads 5.7 GB"),
    Unmeasured("the champion's break search, min", "docs/agents.md", r"--seed 2026` \((\d+) min on the",
               "minutes of search (benchmarks/champion_break.py writes runs/champion_break.json)"),
    Unmeasured("the slowest break decision, s", "docs/evaluation.md", r"up to ([\d.]+) s at load",
               "benchmarks/break_decision.py: seconds a decision under a load it does not control"),
    Unmeasured("training.measure on the recorded games, s", "docs/training.md", r"reads the games back \((\d+) s here",
               "400 seeded shots for three players and 80 recorded games read back"),
    Unmeasured("RLlib tests, s", "docs/training.md", r"Both: (\d+) s \(", "needs the rllib extra"),
    Unmeasured("Tianshou test, s", "docs/training.md", r"the weights: (\d+) s on the", "needs the tianshou extra"),
]


def listing() -> list[str]:
    """Every figure (by default or with ``--long``) and every time left unmeasured,
    with what the text says, without measuring anything."""
    rows = ["| figure | where | measured | the text says |", "|---|---|---|---|"]
    for f in FIGURES:
        rows.append(f"| {f.what} | {f.doc} | {'with --long' if f.long else 'by default'} | {quoted(f.doc, f.pattern)} |")
    rows += ["", "Times the docs quote that this script does not measure again:", "",
             "| time | where | the text says | why not |", "|---|---|---|---|"]
    rows += [f"| {u.what} | {u.doc} | {quoted(u.doc, u.pattern)} | {u.why} |" for u in UNMEASURED]
    return rows


def quoted(doc: str, pattern: str) -> str:
    try:
        return find(pattern, (ROOT / doc).read_text())
    except LookupError:
        return "(not in the text)"


def compare(kind: str, text: str, measured: str) -> str:
    if kind == TIME:
        a, b = float(text), float(measured)
        return "ok" if max(a, b) <= 1.5 * min(a, b) + 1e-9 else "differs"
    return "same" if text == measured else "differs"


def machine() -> str:
    flags = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    model = find(r"model name\s*:\s*(.*)", flags) if "model name" in flags else platform.processor()
    avx512 = "with AVX-512" if "avx512f" in flags else "without AVX-512"
    return (f"{platform.machine()}, {model}, {os.cpu_count()} cores, {avx512}; Python {platform.python_version()}; "
            f"load average {os.getloadavg()[0]:.2f} at start")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--long", action="store_true", help="also the long timings (the test run, the README's matches)")
    ap.add_argument("--out", type=Path, help="also write the table to this markdown file")
    ap.add_argument("--list", action="store_true",
                    help="print every figure and the times left unmeasured (and why), measuring nothing")
    args = ap.parse_args(argv)
    if args.list:
        print("\n".join(listing()))
        return 0
    head = [f"Command: `uv run python benchmarks/docs_figures.py{' --long' if args.long else ''}`",
            f"Machine: {machine()}", "",
            "| figure | where | kind | the text says | measured | |", "|---|---|---|---|---|---|"]
    print("\n".join(head), flush=True)
    rows, bad = [], 0
    try:
        for f in FIGURES:
            if f.long and not args.long:
                continue
            try:
                text = find(f.pattern, (ROOT / f.doc).read_text())
            except LookupError:
                text = "(not in the text)"
            measured = f.measure()
            verdict = "differs" if text.startswith("(") else compare(f.kind, text, measured)
            bad += verdict == "differs" and f.kind == PORTABLE
            kind = f"{f.kind} ({f.why})" if f.why else f.kind
            rows.append(f"| {f.what} | {f.doc} | {kind} | {text} | {measured} | {verdict} |")
            print(rows[-1], flush=True)
    finally:
        shutil.rmtree(scratch(), ignore_errors=True)
    rows.append(f"\nLoad average {os.getloadavg()[0]:.2f} at the end.")
    rows += ["", "Not measured again (`--list`): " + "; ".join(f"{u.what} ({u.doc})" for u in UNMEASURED)
             + (". The README's match times and the test run need `--long`." if not args.long else ".")]
    print(rows[-1])
    if args.out:
        args.out.write_text("# The docs' figures, measured again\n\n" + "\n".join(head + rows) + "\n")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
