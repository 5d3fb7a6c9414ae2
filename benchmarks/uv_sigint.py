"""Does a SIGINT sent to the `uv run` process alone reach its Python child?

Starts `uv run --no-sync python CHILD` (a child that counts the SIGINTs it receives for
3 s) and sends one SIGINT to the uv process only, not to its process group:

- ``pipe``: stdin not a terminal, the signal sent once the child is running;
- ``tty``: stdin a pseudo-terminal, the same;
- ``early``: stdin not a terminal, the signal sent ``--early`` seconds after uv starts.

    uv run python benchmarks/uv_sigint.py --runs 5 --write benchmarks/results/uv_sigint.md
"""

from __future__ import annotations

import argparse
import os
import platform
import pty
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CHILD = """
import signal, time
got = []
signal.signal(signal.SIGINT, lambda s, f: got.append(1))
print("ready", flush=True)
t = time.monotonic()
while time.monotonic() - t < 3:
    time.sleep(0.01)
print("got", len(got), flush=True)
"""


def trial(mode: str, early: float) -> tuple[int, int | None]:
    """(uv's exit code, SIGINTs the child received; None if it never reported)."""
    master = slave = None
    stdin = subprocess.DEVNULL
    if mode == "tty":
        master, slave = pty.openpty()
        stdin = slave
    p = subprocess.Popen(["uv", "run", "--no-sync", "python", "-c", CHILD], cwd=ROOT, stdin=stdin,
                         stdout=subprocess.PIPE, text=True, start_new_session=True)
    if mode == "early":
        time.sleep(early)
    else:
        p.stdout.readline()
    os.kill(p.pid, signal.SIGINT)
    out = p.communicate(timeout=30)[0].split()
    for fd in (master, slave):
        if fd is not None:
            os.close(fd)
    return p.returncode, int(out[-1]) if out and out[-1].isdigit() else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--early", type=float, default=0.05)
    ap.add_argument("--write", default=None, help="append the results to this Markdown file")
    args = ap.parse_args()
    uv = subprocess.run(["uv", "--version"], capture_output=True, text=True).stdout.strip()
    lines = [f"## {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}: {uv}, {platform.system()}, "
             f"load {os.getloadavg()[0]:.1f}", "",
             f"`uv run python benchmarks/uv_sigint.py --runs {args.runs} --early {args.early:g}`", "",
             "| SIGINT to uv alone | child got it | (uv exit code, SIGINTs the child got) per run |",
             "|---|---|---|"]
    for mode in ("pipe", "tty", "early"):
        res = [trial(mode, args.early) for _ in range(args.runs)]
        got = sum(1 for _, n in res if n)
        label = {"pipe": "stdin not a terminal, child running", "tty": "stdin a terminal, child running",
                 "early": f"stdin not a terminal, {args.early:g} s after start"}[mode]
        lines.append(f"| {label} | {got} of {len(res)} | {res} |")
        print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    if args.write:
        head = "\n" if Path(args.write).exists() else "# SIGINT to `uv run` alone\n\n"
        with open(args.write, "a", encoding="utf-8") as f:
            f.write(head + text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
