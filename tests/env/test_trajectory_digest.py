"""The low-level loop's trajectories stay bit for bit those of the code before the speed-ups of issue 16 (the
digests were computed with that code: commit 4a3c8f4).

Bits are only comparable on the CPU the digests were recorded on: numba compiles for the host CPU and numpy picks
its SIMD kernels (AVX-512 or not) at run time, and either may round the last bit differently elsewhere. On another
CPU the test is skipped; `scripts/compare_speed.py` runs both revisions on one machine.
"""

import hashlib

import llvmlite.binding
import numpy as np
import pytest

from symnav.env import AgentConfig, Explorer, run_episode
from symnav.policy import make_policy
from symnav.world import episodes, load_scene

GOLDEN = {
    ("fbe", "procedural:small:0", 0): "d0f672237d9ff4212dc79ad9c96217f85cac851d4731adda9f0c65a6f662fb60",
    ("frontier", "procedural-small/val", 3): "9c188623de8abd759cf8a83522a9afd036d950bcf25d509cd48213213ea7b472",
}
RECORDED_ON = {"cpu": "rocketlake", "avx512": True}  # llvmlite's host CPU and numpy's AVX-512 dispatch


def this_cpu() -> dict:
    features = np._core._multiarray_umath.__cpu_features__
    return {"cpu": llvmlite.binding.get_host_cpu_name(), "avx512": bool(features.get("AVX512F"))}


def trajectory_digest(policy: str, spec: str, index: int, steps: int = 300) -> str:
    """sha256 of an episode's true and estimated paths, area curve and goals (noise on, scan matching)."""
    episode = episodes(spec)[index]
    explorer = Explorer(load_scene(episode.scene), episode, AgentConfig(), index)
    record = run_episode(explorer, make_policy(policy), np.random.default_rng(index), steps)
    digest = hashlib.sha256()
    for part in (record.true_path, record.estimated_path, np.array(record.area_seen_m2)):
        digest.update(np.ascontiguousarray(part, dtype=np.float64).tobytes())
    digest.update(repr(record.goals).encode())
    return digest.hexdigest()


@pytest.mark.skipif(this_cpu() != RECORDED_ON, reason=f"digests recorded on {RECORDED_ON}, not {this_cpu()}")
@pytest.mark.parametrize("case", sorted(GOLDEN))
def test_trajectory_is_bit_identical_to_the_code_before_the_speed_ups(case):
    assert trajectory_digest(*case) == GOLDEN[case]
