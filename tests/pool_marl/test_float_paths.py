"""The probe of stock pooltool's float paths (:mod:`pool_marl.engine.float_paths`) and
the ``stock_bits`` skip it drives: every path agrees where OpenBLAS runs its FMA kernels
and numpy its C-library trigonometry (so the bit tests run there: a skip cannot stand
for a fault of the engine or of the probe), and a forced OpenBLAS kernel that sums
otherwise is named, and skips a bit test instead of failing it."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

from pool_marl.engine.float_paths import stock_agrees

ROOT = Path(__file__).resolve().parents[2]


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    line = next((x for x in text.splitlines() if x.startswith("flags")), "")
    return set(line.partition(":")[2].split())


def test_every_path_agrees_on_a_cpu_with_fma_and_without_avx512():
    flags = _cpu_flags()
    if os.environ.get("OPENBLAS_CORETYPE") or "fma" not in flags or "avx512f" in flags:
        pytest.skip("OpenBLAS or numpy may take other float paths on this CPU or with this OPENBLAS_CORETYPE")
    assert stock_agrees() is None


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="OpenBLAS's x86-64 kernels")
def test_a_kernel_that_sums_otherwise_is_named_and_skips_the_bit_tests():
    """OpenBLAS's Prescott kernel (SSE3, no FMA) sums the rotations unfused: the probe
    names that path with an input, and a bit test against stock skips with it."""
    env = {**os.environ, "OPENBLAS_CORETYPE": "Prescott"}
    test = "tests/pool_marl/test_engine_resolvers.py::test_rotation_as_pooltools_blas_rotation"
    out = subprocess.run([sys.executable, "-m", "pytest", test, "-q", "-rs", "-n", "0", "-p", "no:cacheprovider"], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=600)
    assert "1 skipped" in out.stdout, out.stdout + out.stderr
    reason = ("stock pooltool's floats differ here: numba's np.dot of a 3x3 matrix and a 3-vector "
              "(ptmath.coordinate_rotation) does not round as the engine's ball_ball.rotate, e.g. at ([")
    assert reason in out.stdout, out.stdout
