"""DDPG hyper-parameters: defaults are the paper's; config/ddpg.yaml documents and may override each one."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Union

import yaml


@dataclass(frozen=True)
class DDPGParams:
    hidden_units: int = 512
    """Width of each of the 3 hidden layers of actor and critic."""
    hidden_layers: int = 3
    max_linear_speed: float = 0.25
    """Actor's sigmoid head scaled to [0, this] m/s."""
    max_angular_speed: float = 1.0
    """Actor's tanh head scaled to [-this, this] rad/s."""
    actor_lr: float = 1e-4
    critic_lr: float = 1e-3
    critic_weight_decay: float = 1e-2
    """L2 regularisation of the critic (Adam weight_decay)."""
    gamma: float = 0.99
    tau: float = 0.001
    """Polyak factor of the target networks: target <- tau * online + (1 - tau) * target, every update."""
    policy_average_tau: float = 0.0
    """> 0: training delivers (policy_state_dict, actor.pt) a slower moving average of the online actor, average <-
    this * actor + (1 - this) * average at every actor update, instead of the target actor (0)."""
    init_final_layer: float = 3e-3
    """Output layers start uniform in [-this, this]; hidden layers in [-1/sqrt(fan_in), 1/sqrt(fan_in)]."""
    ou_theta: float = 0.15
    ou_sigma: float = 0.2
    """Ornstein-Uhlenbeck exploration noise, added to the actor's normalised output ([0, 1] and [-1, 1])."""
    saturation_penalty: float = 0.0
    """Weight of an actor-loss penalty on the heads' pre-activations beyond +-saturation_band (0: the paper's actor
    loss, which saturates here; see config/ddpg.yaml)."""
    saturation_band: float = 2.5
    """|pre-activation| allowed without penalty: sigmoid 0.076-0.924 and tanh +-0.987 of the range."""
    turn_smoothness: float = 0.0
    """Weight of an actor-loss penalty on the squared change of the normalised turn rate from the last executed one,
    which the state's last entry holds (w rad/s; 0: the paper's actor loss). Against a turn rate that jitters from one
    step to the next (by 0.33-0.43 rad/s per 0.1 s step on average in trained policies without it), which a real base
    follows poorly; near a goal to its side such a policy can also dither in place."""
    twin_critics: bool = False
    """TD3's clipped double Q: two critics, targets from the smaller (False: the paper's single critic)."""
    target_noise: float = 0.0
    """TD3's target policy smoothing: std of the Gaussian added to pi'(s') in the critic's target (0: none)."""
    target_noise_clip: float = 0.5
    """That noise is clipped to +-this."""
    policy_delay: int = 1
    """The actor and the targets are updated every policy_delay-th critic update (the paper: 1; TD3: 2)."""
    critic_layer_norm: bool = False
    """Each hidden layer of the critics normalised (LayerNorm, Ba et al. 2016) before its ReLU (False: the paper's
    critic). The Linear layers and their initialisation stay the paper's."""
    n_step: int = 1
    """Returns summed over this many steps before bootstrapping (1: the paper's one-step TD target)."""
    replay_priority_alpha: float = 0.0
    """> 0: loss-adjusted prioritized replay (LAP, Fujimoto et al. 2020) with this exponent: transitions drawn in
    proportion to max(|TD error|^this, 1), and the critics' loss a Huber loss (kappa 1) instead of the squared error
    (the reported critic_loss too). 0: uniform replay and the squared error, the paper's. LAP's TD3 used 0.4."""
    replay_size: int = 100_000
    batch_size: int = 64
    learning_starts: int = 1000
    """Environment steps taken with uniformly random actions before the first update (ours: the paper does not
    say how its buffer was first filled)."""
    demonstration_steps: int = 0
    """> 0: the episodes that begin within this many environment steps are driven by a demonstrator (the
    move_base-like baseline on the true pose: training's `demonstrator`) instead of the actor, their transitions
    stored and learned from as the actor's (learning still begins at learning_starts), so that the critic meets
    reached goals from the start (as DDPGfD, Vecerik et al. 2017, fills its buffer; ours: the paper has none).
    0: none, the paper's."""
    updates_per_step: float = 1.0
    """Gradient updates per environment step once learning started: 2 takes two at every step, 0.5 one at every
    second step (the updates of a step are those that bring the count to floor(steps * this))."""

    def __post_init__(self) -> None:
        for name in ("actor_lr", "critic_lr", "tau", "gamma", "max_linear_speed", "max_angular_speed",
                     "updates_per_step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value}")
        if not 0 < self.tau <= 1 or not 0 < self.gamma <= 1:
            raise ValueError("tau and gamma must lie in (0, 1]")
        if not 0 <= self.policy_average_tau <= 1:
            raise ValueError(f"policy_average_tau must lie in [0, 1], got {self.policy_average_tau}")
        for name in ("saturation_penalty", "saturation_band", "turn_smoothness", "target_noise", "target_noise_clip",
                     "replay_priority_alpha"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise ValueError(f"{name} must be a number >= 0, got {getattr(self, name)}")
        if self.demonstration_steps < 0:
            raise ValueError(f"demonstration_steps must be >= 0, got {self.demonstration_steps}")
        for name in ("hidden_units", "hidden_layers", "replay_size", "batch_size", "policy_delay", "n_step"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.batch_size > self.replay_size:
            raise ValueError("batch_size cannot exceed replay_size")


def load_params(path: Union[str, Path, None] = None, **overrides: Any) -> DDPGParams:
    """DDPGParams from a YAML file (keys = field names; unknown keys are errors) and keyword overrides."""
    values: Dict[str, Any] = {}
    if path is not None:
        data = yaml.safe_load(Path(path).read_text()) or {}
        if not isinstance(data, dict):
            raise ValueError(f"{path}: expected a mapping of DDPG parameters")
        values.update(data)
    values.update(overrides)
    known = {f.name: f for f in dataclasses.fields(DDPGParams)}
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ValueError(f"unknown DDPG parameter '{unknown[0]}'")
    defaults = DDPGParams()
    typed = {}
    for key, value in values.items():
        kind = type(getattr(defaults, key))
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or isinstance(value, bool) != (kind is bool):
            raise ValueError(f"DDPG parameter {key} must be {kind.__name__}, got {value!r}")
        typed[key] = value
    return dataclasses.replace(defaults, **typed)
