"""A ring buffer of transitions with separate terminal and truncation handling, and the n-step returns that fill it."""

from __future__ import annotations

from collections import deque
from typing import Deque, Dict, Tuple

import numpy as np


class ReplayBuffer:
    def __init__(self, capacity: int, state_dim: int, action_dim: int, rng: np.random.Generator) -> None:
        self.capacity = capacity
        self._rng = rng
        self.states = np.zeros((capacity, state_dim), dtype=np.float32)
        self.actions = np.zeros((capacity, action_dim), dtype=np.float32)
        self.rewards = np.zeros(capacity, dtype=np.float32)
        self.next_states = np.zeros((capacity, state_dim), dtype=np.float32)
        # 1 only for true terminal states (collision, goal): a time-out is a truncation and bootstraps.
        self.terminals = np.zeros(capacity, dtype=np.float32)
        # Steps between state and next_state: the critic's target discounts next_state by gamma ** steps.
        self.steps = np.ones(capacity, dtype=np.float32)
        self.size = 0
        self.position = 0

    def __len__(self) -> int:
        return self.size

    def add(self, state, action, reward: float, next_state, terminal: bool, steps: int = 1) -> None:
        i = self.position
        self.states[i], self.actions[i], self.rewards[i] = state, action, reward
        self.next_states[i], self.terminals[i], self.steps[i] = next_state, float(terminal), steps
        self.position = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> Dict[str, np.ndarray]:
        if self.size == 0:
            raise ValueError("cannot sample an empty replay buffer")
        index = self._rng.integers(0, self.size, size=batch_size)
        return {"states": self.states[index], "actions": self.actions[index], "rewards": self.rewards[index],
                "next_states": self.next_states[index], "terminals": self.terminals[index],
                "steps": self.steps[index]}

    def state_dict(self) -> Dict[str, np.ndarray]:
        n = self.size
        return {"states": self.states[:n].copy(), "actions": self.actions[:n].copy(), "rewards": self.rewards[:n].copy(),
                "next_states": self.next_states[:n].copy(), "terminals": self.terminals[:n].copy(),
                "steps": self.steps[:n].copy(), "position": np.int64(self.position)}

    def load_state_dict(self, state: Dict[str, np.ndarray]) -> None:
        n = len(state["rewards"])
        if n > self.capacity or state["states"].shape[1:] != self.states.shape[1:]:
            raise ValueError(f"replay buffer of {n} transitions of shape {state['states'].shape[1:]} does not fit "
                             f"capacity {self.capacity} and shape {self.states.shape[1:]}")
        for key in ("states", "actions", "rewards", "next_states", "terminals"):
            getattr(self, key)[:n] = state[key][:n]
        self.steps[:n] = state["steps"][:n] if "steps" in state else 1  # checkpoints from before n-step returns
        self.size = n
        self.position = int(state["position"]) % self.capacity


class NStepWriter:
    """Turns one episode's steps into n-step transitions: (s_t, a_t, r_t + ... + gamma^(k-1) r_(t+k-1), s_(t+k)),
    k = n, or fewer at the end of the episode. A collision or goal ends every pending sum as terminal; a time-out
    (truncation) bootstraps them from the last state. With n = 1 each step goes to the buffer as it comes."""

    def __init__(self, buffer: ReplayBuffer, n_step: int, gamma: float) -> None:
        self.buffer = buffer
        self.n_step = n_step
        self.gamma = gamma
        self._pending: Deque[Tuple[np.ndarray, np.ndarray, float]] = deque()

    def add(self, state, action, reward: float, next_state, terminated: bool, truncated: bool) -> None:
        self._pending.append((state, action, reward))
        if terminated or truncated:
            while self._pending:
                self._write_oldest(next_state, terminated)
        elif len(self._pending) == self.n_step:
            self._write_oldest(next_state, False)

    def _write_oldest(self, next_state, terminal: bool) -> None:
        ret = sum(r * self.gamma ** k for k, (_, _, r) in enumerate(self._pending))
        state, action, _ = self._pending.popleft()
        self.buffer.add(state, action, ret, next_state, terminal, steps=len(self._pending) + 1)
