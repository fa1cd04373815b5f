"""DDPG (Lillicrap et al. 2016) with the paper's settings: one update per environment step."""

from __future__ import annotations

import copy
import io
import math
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
import torch
from torch import nn

from rl_slam.atomic_file import write_atomically

from .networks import Actor, Critic
from .noise import OrnsteinUhlenbeckNoise
from .params import DDPGParams
from .replay_buffer import NStepWriter, PrioritizedReplayBuffer, ReplayBuffer

CHECKPOINT_FORMAT = 2  # 2: networks carry their input scale
_ACTION_LOW = torch.tensor([0.0, -1.0])
_ACTION_HIGH = torch.tensor([1.0, 1.0])
_TWIN_PARTS = ("twin_critic", "twin_critic_target", "twin_critic_optimizer")
_STRUCTURE = ("hidden_units", "hidden_layers", "twin_critics", "critic_layer_norm")
"""Parameters that shape the networks a checkpoint holds."""
AVERAGE_ACTOR = "actor_average"
"""Checkpoint key of the moving average that policy_average_tau > 0 delivers."""


class Restored(NamedTuple):
    """What DDPGAgent.load gives back beside the agent's own state."""
    counters: Dict[str, Any]
    environment_state: Optional[bytes]  # None: the checkpoint holds none


class PreparedBatch(NamedTuple):
    """A replay batch as tensors, with its TD targets (DDPGAgent.prepare_update) and its buffer slots (None for a
    batch given from outside the buffer)."""
    states: torch.Tensor
    actions: torch.Tensor
    target_q: torch.Tensor
    index: Optional[np.ndarray] = None


class CheckpointError(RuntimeError):
    """A checkpoint that cannot be used: missing, corrupt, or from an incompatible configuration."""


def configure_torch() -> None:
    """One thread (two on a busy 2-core machine were 30x slower), denormals flushed (a 2x slowdown), and float32
    matrix products allowed to round their inputs to bfloat16, accumulating in float32, where the CPU multiplies
    bfloat16 natively (AMX, AVX512-BF16): updates about 10 % faster here (README "Training"); no change elsewhere.

    OpenMP's thread count holds for the calling thread only (threads started after the call inherit the flush, not
    the count): call it again in every other thread that runs torch, such as an action server's. A policy acting in
    a thread that had not called it cost 7-14x its CPU time here (a second OpenMP thread spinning beside it)."""
    torch.set_num_threads(1)
    # numpy works out a float type's limits on first use; after the flush the smallest subnormal reads 0, which
    # Debian 13's numpy warns about in every process (gymnasium's spaces ask): work them out before it.
    np.finfo(np.float32), np.finfo(np.float64)
    torch.set_flush_denormal(True)
    torch.set_float32_matmul_precision("medium")


def _adam(parameters, lr: float, weight_decay: float = 0.0) -> torch.optim.Adam:
    try:
        return torch.optim.Adam(parameters, lr=lr, weight_decay=weight_decay, fused=True)
    except (RuntimeError, TypeError):  # older torch (Noetic robots) or no fused CPU kernel
        return torch.optim.Adam(parameters, lr=lr, weight_decay=weight_decay)


class DDPGAgent:
    def __init__(self, state_dim: int, params: DDPGParams, seed: int = 0,
                 observation_scale: Optional[Sequence[float]] = None) -> None:
        """observation_scale: what each state component is divided by before the networks (e.g.
        rl_slam.env.nav_env.observation_scale()); None: ones."""
        self.params = params
        self.state_dim = state_dim
        torch.manual_seed(seed)
        self.rng = np.random.default_rng(seed)
        self.target_noise_rng = torch.Generator().manual_seed(seed)
        self.actor = Actor(state_dim, params, observation_scale)
        self.critic = Critic(state_dim, params, observation_scale)
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.actor_optimizer = _adam(self.actor.parameters(), params.actor_lr)
        self.critic_optimizer = _adam(self.critic.parameters(), params.critic_lr, params.critic_weight_decay)
        if params.twin_critics:
            self.twin_critic = Critic(state_dim, params, observation_scale)
            self.twin_critic_target = copy.deepcopy(self.twin_critic).requires_grad_(False)
            self.twin_critic_optimizer = _adam(self.twin_critic.parameters(), params.critic_lr,
                                               params.critic_weight_decay)
        self.actor_average = (copy.deepcopy(self.actor).requires_grad_(False) if params.policy_average_tau > 0
                              else None)
        self._pair_parameters()
        self.noise = OrnsteinUhlenbeckNoise(2, params.ou_theta, params.ou_sigma, self.rng)
        if params.replay_priority_alpha > 0:
            self.buffer = PrioritizedReplayBuffer(params.replay_size, state_dim, 2, self.rng,
                                                  params.replay_priority_alpha)
        else:
            self.buffer = ReplayBuffer(params.replay_size, state_dim, 2, self.rng)
        self.transitions = NStepWriter(self.buffer, params.n_step, params.gamma)
        self.updates = 0
        self._soft_updates_due = 0
        self._priorities_due: List[Tuple[np.ndarray, np.ndarray]] = []
        self._twin_executor: Optional[ThreadPoolExecutor] = None
        self.twin_critic_cpu_s = 0.0
        """CPU seconds of the twin critic's steps, on their own thread (learn_from)."""

    # --- acting ---------------------------------------------------------------------------------------------

    def act(self, state: np.ndarray, explore: bool) -> np.ndarray:
        """Normalised action ([0, 1], [-1, 1]); with explore, OU noise added and clipped to the limits."""
        with torch.no_grad():
            action = self.actor(torch.as_tensor(state, dtype=torch.float32).unsqueeze(0))[0].numpy()
        if explore:
            action = action + self.noise.sample()
        return np.clip(action, [0.0, -1.0], [1.0, 1.0]).astype(np.float32)

    def policy_state_dict(self) -> Dict[str, torch.Tensor]:
        """The weights of the policy training delivers (actor.pt): a moving average of the online actor, over about
        1/policy_average_tau of its updates, or (policy_average_tau 0) the target actor, over about 1/tau. The
        target actor was the better of it and the online actor in 11 of 15 paired evaluations of finished runs
        (README "Training"); the online actor, with noise, only explores."""
        return (self.actor_target if self.actor_average is None else self.actor_average).state_dict()

    def random_action(self) -> np.ndarray:
        """Uniform over the normalised action space: the warm-up policy before learning starts."""
        return self.rng.uniform([0.0, -1.0], [1.0, 1.0]).astype(np.float32)

    def to_velocity(self, action: np.ndarray) -> np.ndarray:
        """Normalised action -> (v m/s, w rad/s)."""
        return np.asarray(action, dtype=np.float64) * [self.params.max_linear_speed, self.params.max_angular_speed]

    # --- learning -------------------------------------------------------------------------------------------

    def update(self, batch: Optional[Dict[str, np.ndarray]] = None) -> Dict[str, float]:
        """One gradient step of the critic(s); every policy_delay-th call also one of the actor, then a soft
        update of the targets (every call with the paper's policy_delay of 1). The three parts below, in turn."""
        losses = self.learn_from(self.prepare_update(batch))
        self.finish_updates()
        return losses

    def prepare_update(self, batch: Optional[Dict[str, np.ndarray]] = None) -> PreparedBatch:
        """Samples a batch (or takes this one) and computes its TD targets. It reads the replay buffer and the
        target networks, which learn_from() leaves alone: a training loop can prepare the next update's batch while
        the last one learns (rl_slam.agent.train), its targets and replay priorities then one update older."""
        if batch is None:
            batch = self.buffer.sample(self.params.batch_size)
        return PreparedBatch(torch.as_tensor(batch["states"]), torch.as_tensor(batch["actions"]),
                             self._target_q(batch), batch.get("index"))

    def learn_from(self, prepared: PreparedBatch) -> Dict[str, float]:
        """The gradient steps of one update on the online networks; the soft update and the replay priorities they
        call for are left to finish_updates(). With twin critics the twin's step runs on a second thread beside the
        critic's and the actor's (it shares no parameters with them, and the actor learns from the first critic
        alone): the same numbers as one after the other, about a third of the update's CPU time on the other core."""
        states, actions, target_q = prepared.states, prepared.actions, prepared.target_q
        prioritized = isinstance(self.buffer, PrioritizedReplayBuffer)
        td_loss = nn.functional.smooth_l1_loss if prioritized else nn.functional.mse_loss  # LAP's Huber, kappa 1
        twin_step = (self._twin_worker().submit(self._twin_critic_step, states, actions, target_q, td_loss)
                     if self.params.twin_critics else None)
        try:
            losses, q = self._critic_and_actor_steps(states, actions, target_q, td_loss)
        finally:  # the twin's step is over before anything else touches the networks, even after an error
            twin_q = None if twin_step is None else twin_step.result()
        if prioritized and prepared.index is not None:
            with torch.no_grad():  # the larger error of the two critics, as LAP's TD3
                td_error = torch.stack([(p - target_q).abs() for p in (q, twin_q) if p is not None]).amax(dim=0)
            self._priorities_due.append((prepared.index, td_error.numpy()))
        return losses

    def _twin_critic_step(self, states: torch.Tensor, actions: torch.Tensor, target_q: torch.Tensor,
                          td_loss: Callable[..., torch.Tensor]) -> torch.Tensor:
        started = time.thread_time()
        q = self.twin_critic(states, actions)
        self.twin_critic_optimizer.zero_grad(set_to_none=True)
        td_loss(q, target_q).backward()
        self.twin_critic_optimizer.step()
        self.twin_critic_cpu_s += time.thread_time() - started
        return q.detach()

    def _twin_worker(self) -> ThreadPoolExecutor:
        if self._twin_executor is None:  # made on first use: an agent that only acts starts no thread
            self._twin_executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="twin_critic",
                                                     initializer=torch.set_num_threads, initargs=(1,))
        return self._twin_executor

    def _critic_and_actor_steps(self, states: torch.Tensor, actions: torch.Tensor, target_q: torch.Tensor,
                                td_loss: Callable[..., torch.Tensor]) -> Tuple[Dict[str, float], torch.Tensor]:
        q = self.critic(states, actions)
        critic_loss = td_loss(q, target_q)
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()
        q = q.detach()
        self.updates += 1
        if self.updates % self.params.policy_delay:
            return {"critic_loss": critic_loss.item(), "actor_loss": math.nan, "q_mean": q.mean().item()}, q

        for p in self.critic.parameters():
            p.requires_grad_(False)
        raw = self.actor.preactivation(states)
        policy_actions = self.actor.squash(raw)
        actor_loss = -self.critic(states, policy_actions).mean()
        if self.params.saturation_penalty > 0:
            # Keeps the heads out of the flat ends of sigmoid and tanh, where the critic's gradient no longer moves
            # them (before the critic has learned, its first gradients push every state into one saturated corner).
            excess = torch.relu(raw.abs() - self.params.saturation_band)
            actor_loss = actor_loss + self.params.saturation_penalty * (excess ** 2).mean()
        if self.params.turn_smoothness > 0:
            last_turn = states[:, -1] / self.params.max_angular_speed  # the state ends with the last (v, w)
            actor_loss = actor_loss + self.params.turn_smoothness * ((policy_actions[:, 1] - last_turn) ** 2).mean()
        self.actor_optimizer.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_optimizer.step()
        for p in self.critic.parameters():
            p.requires_grad_(True)
        self._soft_updates_due += 1
        return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss.item(), "q_mean": q.mean().item()}, q

    def finish_updates(self) -> None:
        """The soft updates of the targets (and of the policy average) that learn_from()'s actor steps called for
        since the last call, and the new replay priorities of the batches it learned from. learn_from() leaves
        both to this call so that prepare_update() may run beside it."""
        for index, td_error in self._priorities_due:
            self.buffer.update_priorities(index, td_error)
        self._priorities_due.clear()
        with torch.no_grad():
            for _ in range(self._soft_updates_due):
                torch._foreach_lerp_(self._target_parameters, self._online_parameters, self.params.tau)
                if self.actor_average is not None:
                    torch._foreach_lerp_(self._average_parameters, self._actor_parameters,
                                         self.params.policy_average_tau)
        self._soft_updates_due = 0

    def _pair_parameters(self) -> None:
        """Each online network's parameters beside its target's, for the soft update (load_state_dict copies into
        these tensors, so the lists stay valid)."""
        pairs = [(self.actor, self.actor_target), (self.critic, self.critic_target)]
        if self.params.twin_critics:
            pairs.append((self.twin_critic, self.twin_critic_target))
        self._online_parameters = [p for online, _ in pairs for p in online.parameters()]
        self._target_parameters = [p for _, target in pairs for p in target.parameters()]
        self._actor_parameters = list(self.actor.parameters())
        self._average_parameters = [] if self.actor_average is None else list(self.actor_average.parameters())

    def _target_q(self, batch: Dict[str, np.ndarray]) -> torch.Tensor:
        """r + gamma^k * Q'(s', pi'(s')) for non-terminal s', k steps after s (1, or up to n_step); with twin
        critics the smaller of the two target critics, and with target_noise a clipped Gaussian on pi'(s') (TD3,
        Fujimoto et al. 2018)."""
        rewards = torch.as_tensor(batch["rewards"])
        next_states = torch.as_tensor(batch["next_states"])
        discount = (1.0 - torch.as_tensor(batch["terminals"])) * self.params.gamma ** torch.as_tensor(batch["steps"])
        with torch.no_grad():
            next_actions = self.actor_target(next_states)
            if self.params.target_noise > 0:
                noise = (torch.randn(next_actions.shape, generator=self.target_noise_rng)
                         * self.params.target_noise).clamp(
                    -self.params.target_noise_clip, self.params.target_noise_clip)
                next_actions = torch.max(torch.min(next_actions + noise, _ACTION_HIGH), _ACTION_LOW)
            next_q = self.critic_target(next_states, next_actions)
            if self.params.twin_critics:
                next_q = torch.min(next_q, self.twin_critic_target(next_states, next_actions))
            return rewards + discount * next_q

    def critic_loss(self, batch: Dict[str, np.ndarray]) -> float:
        """The TD loss of the critic on a batch, without learning from it."""
        with torch.no_grad():
            q = self.critic(torch.as_tensor(batch["states"]), torch.as_tensor(batch["actions"]))
            return nn.functional.mse_loss(q, self._target_q(batch)).item()

    # --- checkpoints ----------------------------------------------------------------------------------------

    def state_dict(self, counters: Optional[Dict[str, Any]] = None,
                   environment_state: Optional[bytes] = None) -> Dict[str, Any]:
        environment = {} if environment_state is None else {
            "environment": torch.frombuffer(bytearray(environment_state), dtype=torch.uint8)}
        return {
            "format": CHECKPOINT_FORMAT,
            "state_dim": self.state_dim,
            "params": {k: getattr(self.params, k) for k in self.params.__dataclass_fields__},
            "actor": self.actor.state_dict(), "critic": self.critic.state_dict(),
            "actor_target": self.actor_target.state_dict(), "critic_target": self.critic_target.state_dict(),
            "actor_optimizer": self.actor_optimizer.state_dict(),
            "critic_optimizer": self.critic_optimizer.state_dict(),
            **({name: getattr(self, name).state_dict() for name in _TWIN_PARTS} if self.params.twin_critics else {}),
            **({AVERAGE_ACTOR: self.actor_average.state_dict()} if self.actor_average is not None else {}),
            "buffer": {k: torch.from_numpy(np.asarray(v)) for k, v in self.buffer.state_dict().items()},
            "noise": torch.from_numpy(self.noise.state),
            "rng": self.rng.bit_generator.state,  # plain dict of str and int: allowed by weights_only
            "torch_rng": torch.get_rng_state(),
            "target_noise_rng": self.target_noise_rng.get_state(),
            "updates": self.updates,
            "counters": dict(counters or {}),
            **environment,
        }

    def save(self, path: Union[str, Path], counters: Optional[Dict[str, Any]] = None,
             environment_state: Optional[bytes] = None) -> None:
        """Writes a checkpoint atomically: a killed process leaves the previous file intact. environment_state:
        what the environment keeps beside the agent (a training environment's live map), given back by load."""
        save_atomically(self.state_dict(counters, environment_state), Path(path))

    def load(self, path: Union[str, Path]) -> Restored:
        """Restores everything from a checkpoint; returns its counters and environment state. Never executes code
        from the file."""
        state = load_checkpoint(path)
        if state["state_dim"] != self.state_dim:
            raise CheckpointError(f"{path}: checkpoint of a {state['state_dim']}-dim agent does not fit this "
                                  f"{self.state_dim}-dim one")
        for name in _STRUCTURE:  # a twin critic left out of a load would silently start from scratch
            # A field newer than the checkpoint had its default then (critic_layer_norm: the paper's critics).
            written = state["params"].get(name, getattr(DDPGParams(), name))
            if written != getattr(self.params, name):
                raise CheckpointError(f"{path}: checkpoint of an agent with {name} = {written} "
                                      f"does not fit this one ({name} = {getattr(self.params, name)})")
        if self.actor_average is not None and AVERAGE_ACTOR not in state:
            raise CheckpointError(f"{path}: checkpoint without a policy average does not fit an agent with "
                                  f"policy_average_tau = {self.params.policy_average_tau}")
        try:
            names = ("actor", "critic", "actor_target", "critic_target", "actor_optimizer", "critic_optimizer")
            for name in (names + (_TWIN_PARTS if self.params.twin_critics else ())
                         + ((AVERAGE_ACTOR,) if self.actor_average is not None else ())):
                getattr(self, name).load_state_dict(state[name])
            self.buffer.load_state_dict({k: v.numpy() for k, v in state["buffer"].items()})
            self.noise.state = state["noise"].numpy().copy()
            self.rng.bit_generator.state = state["rng"]
            torch.set_rng_state(state["torch_rng"])
            self.target_noise_rng.set_state(state["target_noise_rng"])
        except (KeyError, RuntimeError, ValueError) as exc:
            raise CheckpointError(f"{path}: incompatible checkpoint: {exc}") from None
        self.updates = int(state["updates"])
        return Restored(dict(state["counters"]), checkpoint_environment_state(state))


def checkpoint_environment_state(state: Dict[str, Any]) -> Optional[bytes]:
    """What the environment kept beside the agent (a training run's live map), from load_checkpoint()'s dict; None
    where it kept nothing."""
    environment = state.get("environment")
    return None if environment is None else environment.numpy().tobytes()


def checkpoint_policy(state: Dict[str, Any]) -> Dict[str, Any]:
    """The policy a checkpoint's agent delivers (its policy_state_dict()), from load_checkpoint()'s dict."""
    return state[AVERAGE_ACTOR] if AVERAGE_ACTOR in state else state["actor_target"]


def save_atomically(obj: Any, path: Path) -> None:
    write_atomically(path, lambda stream: torch.save(obj, stream))


def load_checkpoint(path: Union[str, Path]) -> Dict[str, Any]:
    """torch.load with weights_only=True: tensors and plain containers only, no pickled code."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint")
    try:
        data = path.read_bytes()
        state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for a damaged file; all mean the same to the user
        reason = str(exc).strip().split(". ")[0] if str(exc).strip() else type(exc).__name__
        raise CheckpointError(f"{path}: not a readable checkpoint ({reason})") from None
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path}: not an rl_slam checkpoint of format {CHECKPOINT_FORMAT}")
    return state
