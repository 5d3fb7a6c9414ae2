"""The Ray backend past one machine's single node: a two-node cluster started here
(``ray start --head`` and a second ``ray start --address=...``, one CPU each, each
with its own temporary folder), games placed on both nodes, records equal to the
process backend's for the same seed. The cluster is ended by the pids of the two
``ray start --block`` processes this test started."""

from __future__ import annotations

import importlib.util
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from arena_helpers import SMALL, strip_times

import evaluation
from evaluation import GameSettings, Runner
from evaluation.runner import import_ray
from pool_marl.config import GameConfig

pytestmark = [pytest.mark.slow, pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="no ray extra")]

RAY = Path(sys.executable).with_name("ray")
ROOT = Path(__file__).parents[2]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _mine(tmp: Path) -> list[int]:
    """Pids of processes whose command line names ``tmp`` (this cluster's folders)."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                if str(tmp).encode() in Path(f"/proc/{d}/cmdline").read_bytes():
                    out.append(int(d))
            except OSError:
                pass
    return out


@pytest.fixture
def two_nodes(tmp_path):
    ray = import_ray()
    tmp = Path("/tmp") / f"pool-ray-{os.getpid()}"  # short: Ray's socket paths must fit in 107 bytes
    port = _free_port()
    address = f"127.0.0.1:{port}"
    common = ["--block", "--num-cpus=1", "--disable-usage-stats"]
    logs = [open(tmp_path / f"{n}.log", "w") for n in ("head", "node")]  # noqa: SIM115
    starts = [subprocess.Popen([str(RAY), "start", "--head", f"--port={port}", "--include-dashboard=false",
                                f"--temp-dir={tmp}/head", *common], stdout=logs[0], stderr=subprocess.STDOUT,
                               start_new_session=True)]
    try:
        ray.init(address=address)  # waits for the head
        starts.append(subprocess.Popen([str(RAY), "start", f"--address={address}", f"--temp-dir={tmp}/node",
                                        *common], stdout=logs[1], stderr=subprocess.STDOUT, start_new_session=True))
        deadline = time.monotonic() + 120
        while sum(n["Alive"] for n in ray.nodes()) < 2:
            assert time.monotonic() < deadline, (tmp_path / "node.log").read_text()
            time.sleep(0.5)
        ray.shutdown()
        yield address
    finally:
        if ray.is_initialized():
            ray.shutdown()
        for p in reversed(starts):
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(timeout=60)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        deadline = time.monotonic() + 30
        while _mine(tmp) and time.monotonic() < deadline:
            time.sleep(0.5)
        left = _mine(tmp)
        for pid in left:
            os.kill(pid, signal.SIGKILL)
        for f in logs:
            f.close()
        assert not left, f"processes of the cluster outlived it: {left}"


def test_two_node_cluster_plays_on_both_nodes_and_records_equal_the_process_backend(two_nodes):
    # The protocol's example engine (it aims straight at a ball) against random: cheap, and it wins.
    players = ("random", f"exec:{sys.executable} {ROOT / 'examples' / 'straight_engine.py'}")
    kw = dict(games=8, seed=5, settings=GameSettings(GameConfig(layout=SMALL)))
    local = evaluation.play_match(*players, runner=Runner(workers=2, isolation="auto"), **kw)
    cluster = evaluation.play_match(*players, runner=Runner(workers=2, backend="ray", ray_address=two_nodes,
                                                            isolation="auto"), **kw)
    assert strip_times(cluster.records) == strip_times(local.records)
    assert len({r.meta["timing"]["node"] for r in cluster.records}) == 2
