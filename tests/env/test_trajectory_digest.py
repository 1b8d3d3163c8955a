"""The low-level loop's trajectories stay bit for bit those of the code before the speed-ups of issue 16 (the
digests were computed with that code: commit 4a3c8f4).

Bits are only comparable on the CPU the digests were recorded on: numba compiles for the host CPU and numpy picks
its SIMD kernels (AVX-512 or not) at run time, and either may round the last bit differently elsewhere. On another
CPU the test is skipped; `scripts/compare_trajectories.py` runs an old checkout and this tree side by side on one
machine.
"""

import runpy
from pathlib import Path

import llvmlite.binding
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
COMPARE = runpy.run_path(str(ROOT / "scripts" / "compare_trajectories.py"))  # its digest of one episode

GOLDEN = {
    ("fbe", "procedural:small:0", 0): "d0f672237d9ff4212dc79ad9c96217f85cac851d4731adda9f0c65a6f662fb60",
    ("frontier", "procedural-small/val", 3): "9c188623de8abd759cf8a83522a9afd036d950bcf25d509cd48213213ea7b472",
}
RECORDED_ON = {"cpu": "rocketlake", "avx512": True}  # llvmlite's host CPU and numpy's AVX-512 dispatch


def this_cpu() -> dict:
    features = np._core._multiarray_umath.__cpu_features__
    return {"cpu": llvmlite.binding.get_host_cpu_name(), "avx512": bool(features.get("AVX512F"))}


@pytest.mark.skipif(this_cpu() != RECORDED_ON, reason=f"digests recorded on {RECORDED_ON}, not {this_cpu()}")
@pytest.mark.parametrize("case", sorted(GOLDEN))
def test_trajectory_is_bit_identical_to_the_code_before_the_speed_ups(case):
    assert COMPARE["digest"](ROOT, case, 300)[0] == GOLDEN[case]
