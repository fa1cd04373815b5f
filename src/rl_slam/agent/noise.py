"""Ornstein-Uhlenbeck exploration noise (temporally correlated, mean-reverting)."""

from __future__ import annotations

import numpy as np


class OrnsteinUhlenbeckNoise:
    """x <- x + theta * (mu - x) * dt + sigma * sqrt(dt) * N(0, 1); stationary std sigma / sqrt(2 theta) at dt 1."""

    def __init__(self, size: int, theta: float, sigma: float, rng: np.random.Generator, mu: float = 0.0,
                 dt: float = 1.0) -> None:
        self.theta, self.sigma, self.mu, self.dt = theta, sigma, mu, dt
        self._rng = rng
        self.state = np.full(size, mu)

    def reset(self) -> None:
        self.state = np.full_like(self.state, self.mu)

    def sample(self) -> np.ndarray:
        self.state = (self.state + self.theta * (self.mu - self.state) * self.dt
                      + self.sigma * np.sqrt(self.dt) * self._rng.standard_normal(self.state.shape))
        return self.state.copy()
