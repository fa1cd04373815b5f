"""Reward constants. The paper gives the form, not the values: these are ours, chosen as each docstring explains
(README "Training" summarises the sweep; `rosrun rl_slam tune_reward` reruns it)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RewardParams:
    shaped: bool = True
    """True: eq. (final_reward), the dense term minus the map term r_m; False: eq. (reward), the standard one.
    Both use the same constants below, so that they differ only by r_m (a fair comparison)."""
    reached_reward: float = 100.0
    """r_reached: given once, when the robot gets within the goal tolerance (d_min) of the goal (terminal).
    +100, as large as |r_crashed|: at gamma 0.99 and <= 0.025 m per step it is worth only +18 to +30 discounted
    from 3 m away, yet with the dense term "drive to the goal" still beats "stand still", which beats "crash", from
    every start in Env-1 (e.g. 6 m away: about -36, -63, -100; see dense_scale). A sweep
    on Env-1 (8 runs of 20k-85k steps, `rosrun rl_slam tune_reward`) found no constants with which DDPG at the paper's
    hyper-parameters learned (0 of 50 evaluation goals in every run): the choice rests on this value ordering, not
    on a measured win. Measured since with the TD3 agent, which learns (results/2026-12-21_reward_constants): +200
    started learning no sooner and reached no more of the targets that need a detour, and fewer of the others."""
    collision_reward: float = -100.0
    """r_crashed: given once, on a collision (terminal). -100: with -20 (and dense_scale 0.2) the sweep's agent
    stalled no less (35 % time-outs at 20k steps, vs 12 % and 26 % in two runs with -100), and a small
    penalty makes crashing on purpose the best return from far starts once values have propagated. Measured since
    with the TD3 agent (results/2026-12-21_collision_reward, Env-1, 100k steps, two seeds): -150 started learning
    later (92k / 55k steps against 47k / 40k) and collided no less."""
    timeout_reward: float = 0.0
    """Given when an episode runs out of steps. The paper gives r_crashed; a time-out is a truncation here
    (bootstrapped) and the state holds no clock, so any value but 0 would make the reward non-Markovian (and at one
    step in 1000 it would only add ~0.1 per step to a stalled robot's penalty)."""
    decay_rate: float = 0.25
    """gamma_r (1/m) of the dense term 1 - exp(gamma_r * d): a penalty that grows with the distance d. Positive
    (a negative gamma_r would reward being far from the goal). 0.25/m normalises the room: gamma_r * d <= 1.7 over
    the 6.8 m diagonal of a 5.5 m x 4 m room, so the far-to-near penalty ratio stays moderate and the slope
    dr/dd = gamma_r * exp(gamma_r * d) is within 2x of a linear penalty's everywhere; the paper-literal 0.5/m
    (unscaled) makes every step cost up to 29 and DDPG learns to crash (issue 4). Measured since with the TD3
    agent (results/2026-12-21_flat_distance_term, Env-1, 100k steps, two seeds): 0.125/m with dense_scale 0.36 (the
    same slope at the goal, a flatter one far from it) started learning later (61k / 57k steps against 47k / 40k)
    and reached fewer of the targets that need a detour."""
    dense_scale: float = 0.18
    """Multiplies the whole dense term (distance and map terms alike, so their ratio stays the paper's). 0.18 is
    the largest scale (strongest pull towards the goal) for which the worst dense step anywhere in the room (6.8 m
    from the goal, map term at its maximum P * exp(-0.2)) repeated forever, bootstrapped at gamma 0.99, is still
    worth more than r_crashed: 0.18 * (exp(1.7) - 1 + 0.82) / 0.01 = 95 < 100, so standing still never looks worse
    than a collision. Sweep (20k steps): 0.1 (shaped), 0.2 and 1.0 (standard) all stalled (v -> 0) without a success;
    0.2 (0.18 is the same within run-to-run noise) run to 85k steps: 3 reaches in training (68k-75k steps), 0 of 50
    in evaluation; 0.18 with the shaped reward: 2 reaches by 20k steps, 0 of 50 in evaluation. The bottleneck is the
    agent, not these constants: the critic underestimates |Q| about 8x and the sigmoid speed head saturates at 0.
    With the TD3 agent, which learns (results/2026-12-21_reward_constants, Env-1, 100k steps): 0.09 started learning
    at 81k steps instead of 47k and delivered 70 % instead of 87 %; 0.27 started no sooner (61k / 46k against 47k /
    40k, two seeds) and reached no more of the targets that need a detour."""
    view_fov: float = math.pi
    """Field of view (rad) of the laser whose occupied cells enter r_m: the agent's scanner."""
    view_min_range: float = 0.2
    """Minimum range (m) of that scanner: nearer cells do not count."""
    view_max_range: float = 2.0
    """Maximum range (m) of that scanner: farther cells do not count."""

    def __post_init__(self) -> None:
        for name in ("decay_rate", "dense_scale", "view_fov", "view_max_range"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} must be a positive number, got {getattr(self, name)}")
        if not 0 <= self.view_min_range < self.view_max_range:
            raise ValueError("need 0 <= view_min_range < view_max_range")
