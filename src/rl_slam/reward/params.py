"""Reward constants. The paper gives the form, not the values: these are ours, chosen as README "Reward" explains."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RewardParams:
    shaped: bool = True
    """True: eq. (final_reward), the dense term minus the map term r_m; False: eq. (reward), the standard one."""
    reached_reward: float = 100.0
    """r_reached: given once, when the robot gets within the goal tolerance (d_min) of the goal (terminal)."""
    collision_reward: float = -100.0
    """r_crashed: given once, on a collision (terminal)."""
    timeout_reward: float = 0.0
    """Given when an episode runs out of steps. The paper gives r_crashed; a time-out is a truncation here
    (bootstrapped) and the state holds no clock, so any value but 0 would make the reward non-Markovian."""
    decay_rate: float = 0.25
    """gamma_r (1/m) of the dense term 1 - exp(gamma_r * d): a penalty that grows with the distance d."""
    dense_scale: float = 0.1
    """Multiplies the whole dense term (distance and map terms alike, so their ratio stays the paper's). Keeps a
    step's penalty under 0.55, so that standing still (bootstrapped: penalty / (1 - gamma)) never looks worse than
    a collision; the literal, unscaled term makes a quick crash the best return and DDPG learns to crash."""
    view_fov: float = math.pi
    """Field of view (rad) of the laser whose occupied cells enter r_m: the agent's scanner."""
    view_min_range: float = 0.2
    view_max_range: float = 2.0
    """Range (m) of that scanner: cells nearer or farther do not count."""

    def __post_init__(self) -> None:
        for name in ("decay_rate", "dense_scale", "view_fov", "view_max_range"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} must be a positive number, got {getattr(self, name)}")
        if not 0 <= self.view_min_range < self.view_max_range:
            raise ValueError("need 0 <= view_min_range < view_max_range")
