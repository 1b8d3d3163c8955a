"""``import symnav``: registers ``symnav/Explore-v0`` and stays torch-free until a network is asked for; a plain
install (no dev extra) imports every runtime module."""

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


RUNTIME_PROBE = """
import importlib, pkgutil, sys
import symnav

class NoDevTools:  # a plain install: none of the dev extra's packages
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {"hypothesis", "pytest", "xdist", "selenium", "skfmm", "networkx", "mcap_ros2",
                                  "mkdocs", "mkdocstrings"}:
            raise ImportError(f"{name} is a dev tool")

sys.meta_path.insert(0, NoDevTools())
names = [m.name for m in pkgutil.walk_packages(symnav.__path__, "symnav.") if not m.name.startswith("symnav.testing")]
for name in names:
    importlib.import_module(name)
print(len(names))
try:
    importlib.import_module("symnav.testing.fuzz")
except ImportError as exc:
    print("testing:", exc)
"""


def test_a_plain_install_imports_every_runtime_module_and_the_fuzz_harness_needs_the_dev_extra():
    lines = subprocess.run([sys.executable, "-c", RUNTIME_PROBE], capture_output=True, text=True,
                           check=True).stdout.splitlines()
    assert int(lines[0]) > 80  # every module of the runtime package imported
    assert lines[1] == "testing: hypothesis is a dev tool"
