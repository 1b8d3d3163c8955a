"""Policies of other packages: ``module:Class`` and entry points of the group ``symnav.policies`` reach every
process that makes policies, ``symnav evaluate``'s spawned workers included."""

from __future__ import annotations

import sys
import textwrap

import pytest

from symnav.errors import SymnavError
from symnav.eval.evaluate import EvalConfig, evaluate
from symnav.policy import make_policy, plugin_policies

POLICY_MODULE = '''
from symnav.policy import GlobalPolicy


class Straight(GlobalPolicy):
    """Always the cell 40 rows ahead of the agent's cell: a real, if poor, explorer."""

    name = "straight"

    def decide(self, ctx):
        return min(ctx.agent_cell[0] + 40, ctx.map_size - 1), ctx.agent_cell[1]
'''


@pytest.fixture
def plugin_package(tmp_path, monkeypatch):
    """A module ``my_policies`` and an installed distribution that registers its policy as ``straight``."""
    (tmp_path / "my_policies.py").write_text(POLICY_MODULE)
    info = tmp_path / "my_policies-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: my-policies\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(textwrap.dedent("""\
        [symnav.policies]
        straight = my_policies:Straight
        """))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    sys.modules.pop("my_policies", None)


def test_an_entry_point_and_module_class_make_the_same_policy(plugin_package):
    assert plugin_policies() == {"straight": "my_policies:Straight"}
    assert type(make_policy("straight")).__name__ == "Straight"
    assert type(make_policy("my_policies:Straight")) is type(make_policy("straight"))


@pytest.mark.parametrize("name", ["straight", "my_policies:Straight"])
def test_a_plugin_policy_is_evaluated_in_spawned_workers(plugin_package, tmp_path, name):
    cfg = EvalConfig(policy=name, scenes="procedural:small:3", seeds=2, steps=60)
    results = evaluate(cfg, tmp_path / "eval", workers=2, progress=False)
    assert results["complete"] and results["summary"]["episodes"] == 2
    assert results["summary"]["mean"] > 0


def test_a_policy_name_that_imports_nothing_says_why(plugin_package):
    with pytest.raises(SymnavError, match="module 'no_such_module' cannot be imported .*PYTHONPATH"):
        make_policy("no_such_module:Policy")
    with pytest.raises(SymnavError, match="module 'my_policies' has no 'Missing'"):
        make_policy("my_policies:Missing")
    with pytest.raises(SymnavError, match="choose one of: .*straight.*or give module:Class"):
        make_policy("straigt")
    with pytest.raises(SymnavError, match="made a PurePosixPath, not a GlobalPolicy"):
        make_policy("pathlib:PurePosixPath")
