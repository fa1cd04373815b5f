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
        """A batch drawn with replacement (_draw: uniformly here); "index" holds its slots."""
        if self.size == 0:
            raise ValueError("cannot sample an empty replay buffer")
        index = self._draw(batch_size)
        return {"states": self.states[index], "actions": self.actions[index], "rewards": self.rewards[index],
                "next_states": self.next_states[index], "terminals": self.terminals[index],
                "steps": self.steps[index], "index": index}

    def _draw(self, batch_size: int) -> np.ndarray:
        return self._rng.integers(0, self.size, size=batch_size)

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


class SumTree:
    """Non-negative priorities of `capacity` slots in a binary sum tree: drawing slots in proportion to them and
    setting them cost O(log capacity), vectorised over a batch."""

    def __init__(self, capacity: int) -> None:
        self._leaves = 1 << max(capacity - 1, 0).bit_length()
        self._tree = np.zeros(2 * self._leaves)

    @property
    def total(self) -> float:
        return float(self._tree[1])

    def get(self, index) -> np.ndarray:
        return self._tree[np.asarray(index, dtype=np.int64) + self._leaves]

    def set(self, index, priority) -> None:
        node = np.asarray(index, dtype=np.int64).reshape(-1) + self._leaves
        self._tree[node] = priority
        node = np.unique(node // 2)
        while node.size and node[0] >= 1:  # each parent summed anew from its children: no drift from adding differences
            self._tree[node] = self._tree[2 * node] + self._tree[2 * node + 1]
            node = np.unique(node // 2)

    def sample(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """`count` slots, one from each of `count` equal shares of the total (stratified, as Schaul et al. 2016)."""
        mass = (np.arange(count) + rng.random(count)) * (self.total / count)
        node = np.ones(count, dtype=np.int64)
        while node[0] < self._leaves:
            left = 2 * node
            # Rounding can leave a share's mass past the left sum with nothing on the right: stay left then.
            right = (mass > self._tree[left]) & (self._tree[left + 1] > 0)
            mass = np.where(right, mass - self._tree[left], mass)
            node = left + right
        return node - self._leaves


class PrioritizedReplayBuffer(ReplayBuffer):
    """Loss-adjusted prioritized replay (LAP; Fujimoto, Meger and Precup 2020): a transition is drawn in proportion
    to max(|delta|^alpha, 1), delta its TD error when it was last replayed, and a new one at the largest priority so
    far. With a Huber loss (kappa 1) this is, in expectation, uniform replay of a loss that weighs large errors more,
    so unlike PER (Schaul et al. 2016) it needs no importance weights."""

    def __init__(self, capacity: int, state_dim: int, action_dim: int, rng: np.random.Generator,
                 alpha: float) -> None:
        super().__init__(capacity, state_dim, action_dim, rng)
        self.alpha = alpha
        self._priorities = SumTree(capacity)
        self._max_priority = 1.0

    def add(self, state, action, reward: float, next_state, terminal: bool, steps: int = 1) -> None:
        self._priorities.set(self.position, self._max_priority)
        super().add(state, action, reward, next_state, terminal, steps)

    def _draw(self, batch_size: int) -> np.ndarray:
        return self._priorities.sample(batch_size, self._rng)  # in proportion to the priorities

    def priorities(self, index) -> np.ndarray:
        return self._priorities.get(index)

    def update_priorities(self, index: np.ndarray, td_error: np.ndarray) -> None:
        priority = np.maximum(np.abs(td_error) ** self.alpha, 1.0)
        self._max_priority = max(self._max_priority, float(priority.max()))
        self._priorities.set(index, priority)

    def state_dict(self) -> Dict[str, np.ndarray]:
        return {**super().state_dict(), "priorities": self._priorities.get(np.arange(self.size)),
                "max_priority": np.float64(self._max_priority)}

    def load_state_dict(self, state: Dict[str, np.ndarray]) -> None:
        """As ReplayBuffer's; a state saved by uniform replay gives every transition priority 1."""
        super().load_state_dict(state)
        self._priorities = SumTree(self.capacity)
        self._priorities.set(np.arange(self.size), state["priorities"] if "priorities" in state else 1.0)
        self._max_priority = float(state["max_priority"]) if "max_priority" in state else 1.0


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
