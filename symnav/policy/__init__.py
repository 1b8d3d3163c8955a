"""Global policies: the non-learned ones (``fbe``, ``frontier``, ``random``) and the networks, behind one
interface (:class:`~symnav.policy.base.GlobalPolicy`) and one registry (:func:`make_policy`).

docs/design.md, "Global policy"; docs/architecture.md, "Global policies". The registry maps each name to
``"module:attribute"`` of a factory (a :class:`GlobalPolicy` class or a function returning one) and the leading
arguments it takes, imported only when that policy is made, so that the classical policies never import torch.
A policy joins by adding its line here. The learned names come from the networks' architecture table
(:mod:`symnav.policy.architectures`, torch-free); :func:`build_global_policy` and :class:`NetConfig` are
imported from :mod:`symnav.policy.networks` (and torch) only on first use.
"""

from __future__ import annotations

import functools
import importlib
import inspect
from importlib.metadata import entry_points
from types import MappingProxyType

from symnav.errors import SymnavError, did_you_mean
from symnav.policy.architectures import POLICY_NAMES
from symnav.policy.base import GRID, DecisionContext, GlobalPolicy, goal_cell
from symnav.policy.gain import GainCastOracle, GainExplorer, GainOracle
from symnav.policy.teachers import TEACHERS, teacher_policy_name

LEARNED = POLICY_NAMES  # every network of the architecture table is a learned policy
# frontier choosing by a gain: with a learned predictor (its ``predictor`` option), its privileged twin, and the
# twin of the exact (ray-cast) gain
GAIN_POLICIES = {policy.name: policy for policy in (GainExplorer, GainOracle, GainCastOracle)}
PREDICTOR_POLICIES = frozenset(name for name, policy in GAIN_POLICIES.items() if not policy.privileged)
# the option of a policy that names the folder of its weights (beside ``checkpoint``): an evaluation's identity
# records their SHA-256 instead of where they lie
WEIGHTS_OPTIONS = MappingProxyType({name: "predictor" for name in sorted(PREDICTOR_POLICIES)})
# The default explorer of `symnav explore`, `make explore` and ExplorationAgent: the strongest shipped
# non-privileged policy by the rule of docs/policies.md, "The default policy". When another policy wins the rule,
# this line is the one to change (tests/policy/test_default_policy.py checks the rule and every place that names it).
DEFAULT_POLICY = "frontier-gain"
PLUGIN_GROUP = "symnav.policies"  # the entry-point group of policies that other packages register
_NETWORK_ATTRIBUTES = ("build_global_policy", "net_config", "NetConfig")  # imported lazily (torch)

POLICIES = MappingProxyType(
    {
        "fbe": ("symnav.policy.classical:FBEPolicy", ()),
        "frontier": ("symnav.policy.classical:NearestFrontierPolicy", ()),
        "random": ("symnav.policy.classical:RandomGoalPolicy", ()),
        **{teacher_policy_name(name): ("symnav.policy.teachers:TeacherPolicy", (name,)) for name in TEACHERS},
        **{name: (f"symnav.policy.gain:{policy.__name__}", ()) for name, policy in GAIN_POLICIES.items()},
        **{name: ("symnav.policy.learned:load_network_policy", (name,)) for name in LEARNED},
    }
)


def plugin_policies() -> dict[str, str]:
    """The policies other packages register under the entry-point group ``symnav.policies`` (name ->
    ``"module:attribute"``), the Python plugin convention: a package declares, in its ``pyproject.toml``,
    ``[project.entry-points."symnav.policies"] my-policy = "my_package.policies:MyPolicy"`` and, once installed,
    ``my-policy`` is a policy name everywhere, in ``evaluate``'s worker processes too (docs/policies.md)."""
    return {ep.name: ep.value for ep in entry_points(group=PLUGIN_GROUP) if ep.name not in POLICIES}


def make_policy(name: str, **options) -> GlobalPolicy:
    """The global policy registered as ``name``, built with ``options``; options given as None are left out, so
    that a caller can pass its optional settings (``checkpoint=None``) to every policy.

    ``name`` is a registered name (:data:`POLICIES`), a plugin's (:func:`plugin_policies`), or ``module:Class``,
    a :class:`GlobalPolicy` subclass (or a function returning one) importable from ``sys.path``: a name, not an
    object, so that it reaches the worker processes of ``symnav evaluate``, which start afresh (spawn)."""
    if name in POLICIES:
        target, leading = POLICIES[name]
    elif ":" in name or name in (plugins := plugin_policies()):
        target, leading = (name if ":" in name else plugins[name]), ()
    else:
        known = sorted([*POLICIES, *plugins])
        raise SymnavError(f"unknown global policy '{name}'{did_you_mean(name, known)}; choose one of: "
                          f"{', '.join(known)}, or give module:Class of your own GlobalPolicy.")
    factory = functools.partial(_import(name, target), *leading)
    options = {key: value for key, value in options.items() if value is not None}
    signature = inspect.signature(factory)
    unknown = sorted(set(options) - set(signature.parameters))
    if unknown:
        valid = ", ".join(signature.parameters) or "none"
        raise SymnavError(f"policy '{name}' has no option {', '.join(unknown)}; its options are: {valid}.")
    policy = factory(**options)
    if not isinstance(policy, GlobalPolicy):
        raise SymnavError(f"policy '{name}' ({target}) made a {type(policy).__name__}, not a GlobalPolicy; "
                          "subclass symnav.policy.GlobalPolicy.")
    return policy


def _import(name: str, target: str):
    """The factory ``module:attribute`` names, or one sentence saying why it cannot be imported."""
    module, _, attribute = target.partition(":")
    try:
        return getattr(importlib.import_module(module), attribute)
    except ImportError as exc:
        raise SymnavError(f"policy '{name}': module '{module}' cannot be imported ({exc}); put the folder that "
                          "holds it on PYTHONPATH, or install its package.") from None
    except AttributeError:
        raise SymnavError(f"policy '{name}': module '{module}' has no '{attribute}'; give module:Class of a "
                          "GlobalPolicy it defines.") from None


# the registered policies whose ``privileged`` flag is set see the true floor: upper reference rows, never
# baselines (read from each line's class, GlobalPolicy.privileged_with; the networks never are)
PRIVILEGED = frozenset(name for name, (target, leading) in POLICIES.items()
                       if name not in LEARNED and _import(name, target).privileged_with(*leading))


def weights_sha256(name: str, checkpoint: str | None = None, options: dict | None = None) -> str | None:
    """The SHA-256 of the weights policy ``name`` runs with (``checkpoint``, else the shipped ones; for a policy
    of :data:`WEIGHTS_OPTIONS`, the folder its option names, else the shipped predictor); None for a policy without
    weights. Evaluations record it, so that results of retrained weights never mix."""
    if name in WEIGHTS_OPTIONS:
        from symnav.policy.predictor import predictor_digest

        return predictor_digest((options or {}).get(WEIGHTS_OPTIONS[name]))
    if name not in LEARNED:
        return None
    from symnav.policy.checkpoint import weights_digest
    from symnav.policy.learned import shipped_checkpoint

    return weights_digest(checkpoint or shipped_checkpoint(name))


def __getattr__(name: str):
    """``build_global_policy``, ``net_config`` and ``NetConfig`` of :mod:`symnav.policy.networks`, imported (with
    torch) on first use, so that ``import symnav.policy`` stays torch-free for the classical policies."""
    if name in _NETWORK_ATTRIBUTES:
        return getattr(importlib.import_module("symnav.policy.networks"), name)
    raise AttributeError(f"module 'symnav.policy' has no attribute '{name}'")


__all__ = ["DEFAULT_POLICY", "GRID", "LEARNED", "PLUGIN_GROUP", "POLICIES", "PRIVILEGED", "DecisionContext",
           "GlobalPolicy", "NetConfig", "build_global_policy", "goal_cell", "make_policy", "net_config",
           "plugin_policies", "weights_sha256"]
