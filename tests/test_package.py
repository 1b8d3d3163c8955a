"""``import symnav``: registers ``symnav/Explore-v0`` and stays torch-free until a network is asked for."""

import subprocess
import sys

PROBE = """
import sys
import gymnasium
import symnav
import symnav.policy
assert "symnav/Explore-v0" in gymnasium.registry, "not registered"
print("torch" in sys.modules)
env = gymnasium.make("symnav/Explore-v0")
obs, info = env.reset(seed=0)
print(obs.shape, "torch" in sys.modules)
print(symnav.policy.build_global_policy.__module__, "torch" in sys.modules)
"""


def test_import_symnav_registers_the_env_and_torch_loads_only_for_the_networks():
    lines = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True).stdout.split("\n")
    assert lines[0] == "False"  # import symnav, symnav.policy: no torch
    assert lines[1] == "(8, 240, 240) False"  # gymnasium.make and reset of the classical stack: still none
    assert lines[2] == "symnav.policy.networks True"  # build_global_policy, lazily from the networks
