"""The global-policy networks: ANS, the paper's S-ANS with its ablations E-ANS and G-ANS, FBE-RL, and S-ANS-FC.

Every network maps the state ``(B, 8, G, G)`` (local obstacle, explored, agent, visited, then the same four
channels of the whole map pooled to ``G``; docs/architecture.md) to ``(logits[B, 256], value[B, 1])``: logits of
the goal cell ``16 row + col`` on the 16 x 16 grid of the window, and the critic's value. ``forward(state,
frontier=None)`` is the same call for all of them; only ``fbe-rl`` reads ``frontier``.

=========  ==================================  ===========================  ===================================
name       trunk (shared by actor and critic)  actor                        critic after the trunk
=========  ==================================  ===========================  ===================================
ans        conv + max pooling (Sec. 3.2)       flatten, FC                  flatten, FC
s-ans      p4 conv + blur pooling (Sec. 3.4)   flatten, FC                  group pool, SGPP (Sec. 3.5), FC
e-ans      as s-ans                            flatten, FC                  flatten, FC (Sec. 4.5)
g-ans      as s-ans                            flatten, FC                  group pool, global average, FC
fbe-rl     as ans                              as ans, masked to frontiers  as ans (the paper's appendix)
s-ans-fc   as s-ans                            p4 convs, group pool (ours)  as s-ans
=========  ==================================  ===========================  ===================================

``s-ans-fc`` is our variant: its actor has no fully connected layer, so its 16 x 16 logit map rotates exactly
with the input (the ideal actor of the paper's Table 1), where S-ANS leaves that equivariance to training.
The heads never share fully connected layers between actor and critic, so that ``critic_features`` (the vector
entering the critic's first fully connected layer, for the paper's similarity analysis) is defined alike for all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import nn
from torch.distributions import Categorical

from symnav.config import from_dict, to_dict
from symnav.errors import SymnavError
from symnav.nn import ORIENTATIONS, BlurPool, GroupPool, P4ConvP4, P4ConvZ2, SemiGlobalPolarPool, exact_output_size
from symnav.policy.architectures import ARCHITECTURES, POLICY_NAMES, Architecture
from symnav.policy.base import GRID as GOAL_GRID
from symnav.task import task_field

PRESETS = ("default", "paper", "tiny")


@dataclass(frozen=True)
class NetConfig:
    """Sizes of a global-policy network; saved with every checkpoint. Build one with ``net_config(name, preset)``.

    ``widths`` are channels for the plain trunks (ans, fbe-rl) and fields (4 channels each) for the p4 trunks;
    ``pools[i]`` puts a 2x downsample (max pooling, or blur pooling in the p4 trunks) after conv layer ``i``;
    ``leading_pool`` is the size of a max pooling before the first layer (1: none), the same for every network
    (Neural-SLAM's ANS pools by 2, the paper's code not at all). ``padding_mode='circular'`` makes the trunks exactly
    shift-equivariant for shifts by the total stride (for the translation analysis); 90-degree rotation
    exactness holds with ``'zeros'``. ``head_widths`` are the p4 fields of the s-ans-fc actor's 3 x 3 layers.
    ``sgpp_radii`` / ``sgpp_angles``: None picks the SGPP defaults.
    """

    preset: str = "default"
    input_size: int = task_field("window")  # G, the task's window by default (symnav.task)
    in_channels: int = 8
    leading_pool: int = 2
    widths: tuple[int, ...] = (32, 64, 128, 64, 32)
    pools: tuple[bool, ...] = (True, True, True, False, False)
    kernel_size: int = 3
    padding_mode: str = "zeros"
    blur_size: int = 3
    group_pool: str = "max"
    actor_hidden: int = 128
    critic_hidden: tuple[int, ...] = (128, 128)
    head_widths: tuple[int, ...] = (16, 16)
    sgpp_radii: int | None = None
    sgpp_angles: int | None = None

    def __post_init__(self) -> None:
        positive = [self.input_size, self.in_channels, self.leading_pool, self.kernel_size, self.blur_size,
                    self.actor_hidden, *self.widths, *self.critic_hidden, *self.head_widths]
        if not self.widths or min(positive) < 1:
            raise SymnavError(f"network config: sizes and widths must be positive, got {positive}; fix the config.")
        if len(self.pools) != len(self.widths):
            raise SymnavError(f"network config: pools has {len(self.pools)} entries for {len(self.widths)} "
                              f"widths; give one true/false per conv layer.")
        if self.input_size % GOAL_GRID:
            raise SymnavError(f"network config: input_size {self.input_size} is not a multiple of {GOAL_GRID}, "
                              f"the goal grid; use the task's window (symnav.task).")
        if self.kernel_size % 2 == 0:
            raise SymnavError(f"network config: kernel_size {self.kernel_size} is even; use an odd kernel (3).")
        if self.padding_mode not in ("zeros", "circular"):
            raise SymnavError(f"network config: padding_mode '{self.padding_mode}' is unknown; use 'zeros' or "
                              f"'circular'.")
        if self.group_pool not in ("max", "mean"):
            raise SymnavError(f"network config: group_pool '{self.group_pool}' is unknown; use 'max' or 'mean'.")

    def to_dict(self) -> dict:
        """Plain JSON types (tuples become lists), as :func:`symnav.config.to_dict`."""
        return to_dict(self)

    @classmethod
    def from_dict(cls, data: dict) -> NetConfig:
        """Inverse of ``to_dict``, with the config loader of every stage (:func:`symnav.config.from_dict`):
        SymnavError naming an unknown key or a value of the wrong type."""
        return from_dict(cls, data, "net")


def net_config(name: str, preset: str = "default") -> NetConfig:
    """The preset sizes of network ``name``.

    - ``default`` (trains in about an hour on two CPU cores): a leading 4 x 4 max pooling, then Neural-SLAM's
      ANS trunk with two 2x poolings instead of three (240 -> 60 -> 30 -> 15: 80 cm cells of the whole map,
      20 cm of the local crop, ample for goals on a 3 m grid, and a third of the cost of Neural-SLAM's 2 x 2
      pooling); the p4 trunks get the same leading pooling (so every network sees the same 60 x 60 input) and
      fields (16, 32, 64, 32, 8): the middle layers match ANS's parameter count (a p4 field pair holds 4 x 9
      weights), the last one matches ANS's 32 output channels, so every actor sees 15 x 15 x 32 = 7,200
      features and the heads have the same size for all networks. Fully connected widths of 128 keep every
      network's weights under 10 MB (``symnav bench --nets`` gives the cost a state on one core).
    - ``paper``: the widths of the paper's code (docs/background.md, "The trunks"): no leading downsample, 30 x 30
      trunk output, ANS 28,800 -> 512 features, S-ANS fields (32, 64, 128, 64, 32) and 115,200 -> 512, critic
      512 -> 256, SGPP with 30 rings (the paper's 3,840 = 128 raw channels x 30 becomes 32 pooled fields x 30,
      as exact invariance needs). Days to train on a CPU; kept for reference and timing. Where the paper's
      code is not exact we depart from it in every preset: a 3-tap blur (its 4-tap blur on odd maps is not
      rotation-exact), group pooling before SGPP, and a ReLU between the actor's two fully connected layers
      (its S-ANS actor has none, its ANS actor has one; we give every network the same head).
    - ``tiny``: a 64 x 64 input and a few channels, for tests.
    """
    arch = _architecture(name)
    p4 = arch.trunk == "p4"
    if preset == "default":
        return NetConfig(preset=preset, leading_pool=4, widths=(16, 32, 64, 32, 8) if p4 else (32, 64, 128, 64, 32),
                         pools=(True, True, False, False, False))
    if preset == "paper":
        return NetConfig(preset=preset, leading_pool=1, widths=(32, 64, 128, 64, 32), actor_hidden=512,
                         critic_hidden=(512, 256), head_widths=(32, 32), sgpp_radii=30)
    if preset == "tiny":
        return NetConfig(preset=preset, input_size=64, widths=(4, 8, 2) if p4 else (8, 16, 8),
                         pools=(True, False, False), actor_hidden=16, critic_hidden=(16, 16), head_widths=(4,))
    raise SymnavError(f"network preset '{preset}' is unknown; use one of {PRESETS}.")


def _architecture(name: str) -> Architecture:
    if name not in ARCHITECTURES:
        raise SymnavError(f"policy network '{name}' is unknown; use one of {POLICY_NAMES}.")
    return ARCHITECTURES[name]


def _leading_pool(cfg: NetConfig) -> tuple[list[nn.Module], int]:
    """The optional ``k x k`` max pooling of the state, the same for every network so that all see the same input
    (Neural-SLAM's ANS pools by 2; exact for rotations when ``k`` divides the map and for shifts by multiples
    of ``k``)."""
    k = cfg.leading_pool
    if k == 1:
        return [], cfg.input_size
    size = exact_output_size(cfg.input_size, k, k, 0, cfg.padding_mode == "circular", "leading max pooling")
    return [nn.MaxPool2d(k)], size


def _append_blur_pool(layers: list[nn.Module], cfg: NetConfig, size: int) -> int:
    """Append a 2x blur pooling for ``size x size`` maps to ``layers``; return the new size."""
    layers.append(BlurPool(2, cfg.blur_size, padding_mode=cfg.padding_mode, in_size=size))
    return layers[-1].out_size(size)


class PlainTrunk(nn.Module):
    """The ANS convolutional block: 3 x 3 conv + ReLU layers with 2 x 2 max pooling (docs/background.md, "The
    trunks")."""

    def __init__(self, cfg: NetConfig):
        super().__init__()
        circular = cfg.padding_mode == "circular"
        layers, size = _leading_pool(cfg)
        channels = cfg.in_channels
        for width, pool in zip(cfg.widths, cfg.pools, strict=True):
            layers += [nn.Conv2d(channels, width, cfg.kernel_size, padding=cfg.kernel_size // 2,
                                 padding_mode=cfg.padding_mode), nn.ReLU()]
            channels = width
            if pool:
                size = exact_output_size(size, 2, 2, 0, circular, "max pooling")
                layers.append(nn.MaxPool2d(2))
        self.layers = nn.Sequential(*layers)
        self.out_channels, self.out_size = channels, size

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.layers(state)


class P4Trunk(nn.Module):
    """The S-ANS convolutional block: a lifting p4 conv, p4 convs, ReLU, blur pooling; output a p4 map."""

    def __init__(self, cfg: NetConfig):
        super().__init__()
        layers, size = _leading_pool(cfg)
        fields = None
        for width, pool in zip(cfg.widths, cfg.pools, strict=True):
            conv_args = dict(kernel_size=cfg.kernel_size, padding_mode=cfg.padding_mode, in_size=size)
            if fields is None:
                layers.append(P4ConvZ2(cfg.in_channels, width, **conv_args))
            else:
                layers.append(P4ConvP4(fields, width, **conv_args))
            layers.append(nn.ReLU())
            fields = width
            if pool:
                size = _append_blur_pool(layers, cfg, size)
        self.layers = nn.Sequential(*layers)
        self.out_fields, self.out_size = fields, size
        self.out_channels = fields * ORIENTATIONS

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.layers(state)


def mlp(in_features: int, hidden: tuple[int, ...], out_features: int) -> nn.Sequential:
    """Fully connected layers with ReLU between them."""
    layers: list[nn.Module] = []
    for width in hidden:
        layers += [nn.Linear(in_features, width), nn.ReLU()]
        in_features = width
    layers.append(nn.Linear(in_features, out_features))
    return nn.Sequential(*layers)


def goal_head_geometry(size: int, grid: int = GOAL_GRID) -> tuple[int, int, int]:
    """``(kernel, stride, padding)`` of a window op that maps ``size`` cells exactly onto ``grid`` cells.

    Stride ``ceil(size / grid)``, the smallest kernel that covers a stride (2 with padding 1 for 15 -> 16 and
    30 -> 16), and a padding that obeys the exactness rule of ``symnav.nn.exact``.
    """
    stride = math.ceil(size / grid)
    deficit = (grid - 1) * stride - size  # = 2 padding - kernel
    kernel = stride if (stride - deficit) % 2 == 0 else stride + 1
    while kernel + deficit < 0:
        kernel += 2
    return kernel, stride, (kernel + deficit) // 2


class P4GoalHead(nn.Module):
    """The s-ans-fc actor: p4 3 x 3 conv layers, a p4 conv onto the 16 x 16 goal grid, group pooling.

    Fully convolutional, so the 16 x 16 logit map rotates exactly with the input. The last layer always pads
    with zeros (circular padding would not map the trunk's grid onto 16 x 16).
    """

    def __init__(self, cfg: NetConfig, in_fields: int, size: int):
        super().__init__()
        layers: list[nn.Module] = []
        for width in cfg.head_widths:
            layers += [P4ConvP4(in_fields, width, cfg.kernel_size, padding_mode=cfg.padding_mode, in_size=size),
                       nn.ReLU()]
            in_fields = width
        kernel, stride, padding = goal_head_geometry(size)
        layers += [P4ConvP4(in_fields, 1, kernel, stride, padding, in_size=size), GroupPool(cfg.group_pool),
                   nn.Flatten()]
        self.layers = nn.Sequential(*layers)

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return self.layers(features)


class GlobalMean(nn.Module):
    """Global average pooling over the map: ``(B, C, H, W)`` -> ``(B, C)``."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x.mean(dim=(-2, -1))


def frontier_cells(frontier: torch.Tensor, size: int) -> torch.Tensor:
    """Reduce the local frontier map ``(B, G, G)`` to ``(B, 256)``: a goal cell is a frontier cell if any of its
    ``G/16 x G/16`` pixels is one (row-major over the 16 x 16 grid)."""
    if frontier.dim() != 3 or frontier.shape[-2:] != (size, size):
        raise SymnavError(f"fbe-rl needs the local frontier map as (B, {size}, {size}), got "
                          f"{tuple(frontier.shape)}; pass ctx.frontier of the decision.")
    cell = size // GOAL_GRID
    pooled = torch.nn.functional.max_pool2d((frontier != 0).to(torch.float32)[:, None], cell)
    return pooled.flatten(1) > 0


@dataclass(frozen=True)
class PolicyStep:
    """What :meth:`GlobalPolicyNet.act` returns for a batch of B states."""

    action: torch.Tensor  # (B,) int64: drawn, the arg-max, or the actions given to score
    log_prob: torch.Tensor  # (B,) log-probability of ``action`` under the goal distribution
    entropy: torch.Tensor  # (B,) entropy of the goal distribution
    value: torch.Tensor  # (B,) the critic's value
    logits: torch.Tensor  # (B, 256) the actor's logits (-inf on cells FBE-RL masks)


class GlobalPolicyNet(nn.Module):
    """An actor-critic global policy: ``forward(state, frontier=None) -> (logits[B, 256], value[B, 1])``, on full
    states or on states already pooled by :meth:`pool_states`; :meth:`act` is the one entry point for acting and
    for scoring actions."""

    def __init__(self, name: str, cfg: NetConfig):
        super().__init__()
        arch = _architecture(name)
        self.name, self.cfg, self.masks_frontiers = name, cfg, arch.masks_frontiers
        self.trunk = P4Trunk(cfg) if arch.trunk == "p4" else PlainTrunk(cfg)
        size, channels = self.trunk.out_size, self.trunk.out_channels
        features = channels * size * size
        if arch.actor == "p4conv":
            self.actor = P4GoalHead(cfg, self.trunk.out_fields, size)
        else:
            self.actor = nn.Sequential(nn.Flatten(), mlp(features, (cfg.actor_hidden,), GOAL_GRID * GOAL_GRID))
        if arch.critic == "flatten":
            self.critic_pool = nn.Flatten()
        elif arch.critic == "sgpp":
            sgpp = SemiGlobalPolarPool(size, cfg.sgpp_radii, cfg.sgpp_angles)
            self.critic_pool = nn.Sequential(GroupPool(cfg.group_pool), sgpp, nn.Flatten())
            features = channels // ORIENTATIONS * sgpp.n_radii
        else:
            self.critic_pool = nn.Sequential(GroupPool(cfg.group_pool), GlobalMean())
            features = channels // ORIENTATIONS
        self.critic_head = mlp(features, cfg.critic_hidden, 1)

    @property
    def pooled_size(self) -> int:
        """The side of a state after the leading pooling: :meth:`forward` also takes states already pooled."""
        return self.cfg.input_size // self.cfg.leading_pool

    def pool_states(self, state: torch.Tensor) -> torch.Tensor:
        """States ``(B, C, G, G)`` of any dtype max-pooled by ``leading_pool``, as the trunk's first layer does:
        :meth:`forward` computes bit for bit the same on the result, so a batch used many times (the PPO and
        imitation updates) is pooled once instead of in every minibatch."""
        self._check_shape(state, self.cfg.input_size)
        k, p = self.cfg.leading_pool, self.pooled_size
        return state.reshape(*state.shape[:2], p, k, p, k).amax(dim=(3, 5))

    def _check_shape(self, state: torch.Tensor, *sizes: int) -> None:
        if state.dim() != 4 or state.shape[1] != self.cfg.in_channels or state.shape[2] not in sizes \
                or state.shape[3] != state.shape[2]:
            shapes = " or ".join(f"(B, {self.cfg.in_channels}, {n}, {n})" for n in sizes)
            raise SymnavError(f"policy '{self.name}' takes states of shape {shapes}, got {tuple(state.shape)}; "
                              "build the state with the network's input_size.")

    def _trunk_features(self, state: torch.Tensor) -> torch.Tensor:
        self._check_shape(state, *dict.fromkeys((self.cfg.input_size, self.pooled_size)))
        # channels-last runs the CPU convolutions and poolings 2-4x faster (symnav.policy.bench)
        state = state.contiguous(memory_format=torch.channels_last)
        if state.shape[-1] != self.cfg.input_size:  # already pooled: skip the leading pooling
            return self.trunk.layers[1:](state)
        return self.trunk(state)

    def forward(self, state: torch.Tensor, frontier: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        features = self._trunk_features(state)
        logits = self.actor(features)
        value = self.critic_head(self.critic_pool(features))
        if self.masks_frontiers:
            if frontier is None:
                raise SymnavError("policy 'fbe-rl' needs the local frontier map; call forward(state, frontier).")
            cells = frontier_cells(frontier, self.cfg.input_size).to(logits.device)
            cells = cells | ~cells.any(dim=1, keepdim=True)  # no frontier at all: fall back to all cells
            logits = logits.masked_fill(~cells, float("-inf"))
        return logits, value

    def act(
        self,
        state: torch.Tensor,
        frontier: torch.Tensor | None = None,
        action: torch.Tensor | None = None,
        *,
        deterministic: bool = False,
        generator: torch.Generator | None = None,
    ) -> PolicyStep:
        """The goal distribution ``softmax(logits)`` (paper Sec. 3.2) of each state, and its ``action``: drawn
        from it (with ``generator``, else torch's global generator), its arg-max with ``deterministic``, or, when
        ``action`` is given, those actions scored (PPO's update)."""
        logits, value = self(state, frontier)
        return self.step_from(logits, value.squeeze(-1), action, deterministic=deterministic, generator=generator)

    @staticmethod
    def step_from(
        logits: torch.Tensor,
        value: torch.Tensor,
        action: torch.Tensor | None = None,
        *,
        deterministic: bool = False,
        generator: torch.Generator | None = None,
    ) -> PolicyStep:
        """:meth:`act` on the outputs of a forward pass (``logits`` (B, 256), ``value`` (B,)): the goal
        distribution and its action, drawn, the arg-max, or the ``action`` given, scored. A batched evaluation
        (:func:`symnav.policy.learned.decide_together`) calls it on each row of one forward over many episodes."""
        dist = Categorical(logits=logits)
        if action is None:
            if deterministic:
                action = logits.argmax(dim=-1)
            else:
                action = torch.multinomial(dist.probs, 1, True, generator=generator).squeeze(-1)
        return PolicyStep(action, dist.log_prob(action), dist.entropy(), value, logits)

    def critic(self, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``(value[B, 1], critic features[B, F])`` from one trunk pass."""
        features = self.critic_pool(self._trunk_features(state)).flatten(1)
        return self.critic_head(features), features

    def critic_features(self, state: torch.Tensor) -> torch.Tensor:
        """The critic's features before its fully connected layers, ``(B, F)`` (the paper's appendix, Eq. 6)."""
        return self.critic(state)[1]


def build_global_policy(name: str, cfg: NetConfig | None = None) -> GlobalPolicyNet:
    """The network ``name`` (one of ``POLICY_NAMES``) with ``cfg`` (default: ``net_config(name)``)."""
    _architecture(name)
    return GlobalPolicyNet(name, net_config(name) if cfg is None else cfg)


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
