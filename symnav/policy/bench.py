"""Speed of the global-policy networks and of the p4 convolution (behind ``symnav bench --nets``).

Figures are medians over ``repeats`` timed runs after one warm-up, per state of a batch, float32, on the
threads given (``torch.get_num_threads()`` by default). Forward runs under ``torch.no_grad`` (as in rollouts),
where p4 layers reuse their filter banks; forward+backward back-propagates ``logsumexp(logits) + value`` (as a PPO
update does). A decision is one forward pass of one state, as an evaluation episode makes it.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable

import torch
from torch import nn

from symnav.nn import P4ConvP4, P4ConvZ2
from symnav.policy.networks import POLICY_NAMES, PRESETS, build_global_policy, net_config, parameter_count
from symnav.timing import median_seconds


def warm_median_seconds(run: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``run()`` over ``repeats`` calls after one warm-up call."""
    run()
    return median_seconds(itertools.repeat(run, repeats))


def _forward_ms(module: Callable, inputs: tuple, batch: int, repeats: int) -> float:
    def forward() -> None:
        with torch.no_grad():
            module(*inputs)

    return 1000 * warm_median_seconds(forward, repeats) / batch


def _forward_and_backward_ms(module: Callable, inputs: tuple, loss: Callable, batch: int,
                             repeats: int) -> tuple[float, float]:
    def forward_backward() -> None:
        loss(module(*inputs)).backward()

    return _forward_ms(module, inputs, batch, repeats), 1000 * warm_median_seconds(forward_backward, repeats) / batch


def bench_network(name: str, preset: str, batch: int = 8, repeats: int = 5) -> dict:
    """Parameters, weight size and ms per state of network ``name`` with ``preset``."""
    torch.manual_seed(0)
    model = build_global_policy(name, net_config(name, preset))
    size = model.cfg.input_size
    state = torch.rand(batch, 8, size, size)
    frontier = torch.rand(batch, size, size) < 0.01
    forward_ms, forward_backward_ms = _forward_and_backward_ms(
        model, (state, frontier), lambda out: out[0].logsumexp(1).sum() + out[1].sum(), batch, repeats)
    decision_ms = _forward_ms(model, (state[:1], frontier[:1]), 1, repeats)
    params = parameter_count(model)
    return {"policy": name, "preset": preset, "parameters": params, "weights_mb": round(params * 4 / 1e6, 2),
            "decision_ms": round(decision_ms, 2), "forward_ms_per_state": round(forward_ms, 2),
            "forward_backward_ms_per_state": round(forward_backward_ms, 2)}


def _layer_pairs(size: int) -> list[tuple[str, int, int, int, bool]]:
    """(label, input channels, output channels, map size, lifting) of the default p4 trunk's layers, the first
    on ``size x size`` maps (120 in the default preset)."""
    return [(f"P4ConvZ2 8 -> 16 fields @ {size}", 8, 64, size, True),
            (f"P4ConvP4 16 -> 32 fields @ {size // 2}", 64, 128, size // 2, False),
            (f"P4ConvP4 32 -> 64 fields @ {size // 4}", 128, 256, size // 4, False)]


def bench_p4_against_plain(batch: int = 8, repeats: int = 5, size: int = 120) -> list[dict]:
    """The p4 convolution (forward+backward rebuilds the filter bank every pass) against a plain 3 x 3
    convolution with the same input and output channel counts, on the layer sizes of the default S-ANS trunk
    (target: at most 1.3x)."""
    rows = []
    for label, c_in, c_out, n, lifting in _layer_pairs(size):
        x = torch.rand(batch, c_in, n, n).contiguous(memory_format=torch.channels_last).requires_grad_()
        p4 = P4ConvZ2(c_in, c_out // 4) if lifting else P4ConvP4(c_in // 4, c_out // 4)
        plain = nn.Conv2d(c_in, c_out, 3, padding=1)
        row = {"layer": label, "batch": batch}
        for key, module in (("p4", p4), ("plain", plain)):
            fwd, fwd_bwd = _forward_and_backward_ms(module, (x,), torch.sum, 1, repeats)
            row[f"{key}_forward_ms"], row[f"{key}_forward_backward_ms"] = round(fwd, 2), round(fwd_bwd, 2)
        row["ratio_forward_backward"] = round(row["p4_forward_backward_ms"] / row["plain_forward_backward_ms"], 3)
        rows.append(row)
    return rows


def bench_e2cnn(batch: int = 8, repeats: int = 5, size: int = 120) -> dict:
    """e2cnn's ``R2Conv`` on the regular representation of C4 against a plain convolution (optional baseline)."""
    try:
        from e2cnn import gspaces
        from e2cnn import nn as enn
    except ImportError:
        return {"available": False, "reason": "e2cnn is not installed (pip install e2cnn==0.2.3)"}
    label, c_in, c_out, n, _ = _layer_pairs(size)[1]
    space = gspaces.Rot2dOnR2(4)
    in_type = enn.FieldType(space, c_in // 4 * [space.regular_repr])
    conv = enn.R2Conv(in_type, enn.FieldType(space, c_out // 4 * [space.regular_repr]), 3, padding=1)
    plain = nn.Conv2d(c_in, c_out, 3, padding=1)
    x = torch.rand(batch, c_in, n, n).contiguous(memory_format=torch.channels_last).requires_grad_()
    e2_fwd, e2_fb = _forward_and_backward_ms(lambda t: conv(enn.GeometricTensor(t, in_type)).tensor, (x,),
                                             torch.sum, 1, repeats)
    _, plain_fb = _forward_and_backward_ms(plain, (x,), torch.sum, 1, repeats)
    return {"available": True, "layer": label.replace("P4ConvP4", "R2Conv"), "e2cnn_forward_ms": round(e2_fwd, 2),
            "e2cnn_forward_backward_ms": round(e2_fb, 2), "plain_forward_backward_ms": round(plain_fb, 2),
            "ratio_forward_backward": round(e2_fb / plain_fb, 3)}


def bench_nets(presets: Iterable[str] = PRESETS, names: Iterable[str] = POLICY_NAMES, batch: int = 8,
               repeats: int = 5, threads: int | None = None, layer_size: int = 120) -> dict:
    """``symnav bench --nets``: every network and preset, the p4-against-plain layers (the first on
    ``layer_size`` maps), and e2cnn if installed."""
    previous = torch.get_num_threads()
    if threads is not None:
        torch.set_num_threads(threads)
    try:
        result = {"torch": torch.__version__, "threads": torch.get_num_threads(), "batch": batch, "repeats": repeats,
                  "networks": [bench_network(name, preset, batch, repeats) for preset in presets for name in names],
                  "p4_vs_plain": bench_p4_against_plain(batch, repeats, layer_size),
                  "e2cnn": bench_e2cnn(batch, repeats, layer_size)}
    finally:
        torch.set_num_threads(previous)
    return result


def format_nets(result: dict) -> str:
    """A plain-text table of ``bench_nets``'s result."""
    lines = [f"torch {result['torch']}, {result['threads']} threads, batch {result['batch']}, "
             f"median of {result['repeats']} (ms per state; decision: one state alone)",
             f"{'policy':10} {'preset':8} {'params':>11} {'MB':>7} {'decision':>9} {'forward':>9} {'fwd+bwd':>9}"]
    lines += [f"{r['policy']:10} {r['preset']:8} {r['parameters']:>11,} {r['weights_mb']:>7.2f} "
              f"{r['decision_ms']:>9.2f} {r['forward_ms_per_state']:>9.2f} {r['forward_backward_ms_per_state']:>9.2f}"
              for r in result["networks"]]
    lines.append("p4 convolution against a plain one (batch, ms forward+backward):")
    lines += [f"  {r['layer']:32} p4 {r['p4_forward_backward_ms']:8.2f}  plain {r['plain_forward_backward_ms']:8.2f}"
              f"  ratio {r['ratio_forward_backward']:.2f}" for r in result["p4_vs_plain"]]
    e2 = result["e2cnn"]
    lines.append(f"  {e2['layer']:32} e2cnn {e2['e2cnn_forward_backward_ms']:5.2f}  plain "
                 f"{e2['plain_forward_backward_ms']:8.2f}  ratio {e2['ratio_forward_backward']:.2f}"
                 if e2["available"] else f"  e2cnn: {e2['reason']}")
    return "\n".join(lines)
