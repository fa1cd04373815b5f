"""The reward of one step, from the robot's estimated pose, the goal, the map and the step's event."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from rl_slam.sim.outcome import Outcome

from .params import RewardParams


@dataclass(frozen=True)
class RewardTerms:
    total: float
    distance_term: float
    """1 - exp(gamma_r * d), before dense_scale."""
    map_term: float
    """r_m = P * mean_j exp(-c_j) over the k occupied cells in view (0 when k = 0 or not shaped)."""
    event_term: float
    """r_reached, r_crashed, the time-out reward, or 0."""
    occupied_in_view: int
    """k."""


def occupied_cells_in_view(cells_xy: np.ndarray, pose: Sequence[float], params: RewardParams) -> np.ndarray:
    """Distances c_j (m) from the robot to the occupied cells (N x 2, map frame) inside the laser's field of view
    and range; occlusion is not modelled (the paper's "in the field of view")."""
    cells_xy = np.asarray(cells_xy, dtype=float).reshape(-1, 2)
    dx, dy = cells_xy[:, 0] - pose[0], cells_xy[:, 1] - pose[1]
    distance = np.hypot(dx, dy)
    bearing = np.arctan2(dy, dx) - pose[2]
    bearing = (bearing + math.pi) % (2.0 * math.pi) - math.pi
    visible = ((distance >= params.view_min_range) & (distance <= params.view_max_range)
               & (np.abs(bearing) <= params.view_fov / 2.0))
    return distance[visible]


def compute_reward(goal_distance: float, event: Outcome, occupied_distances: np.ndarray, map_confidence: float,
                   params: RewardParams) -> RewardTerms:
    """Eq. (reward) or, with params.shaped, eq. (final_reward) of the paper.

    goal_distance: d (m) from the estimated pose to the goal; occupied_distances: c_j of occupied_cells_in_view;
    map_confidence: P in [0.5, 1] (see README "Reward": a normalised posterior confidence).
    """
    if not math.isfinite(goal_distance) or goal_distance < 0:
        raise ValueError(f"goal_distance must be a finite distance, got {goal_distance}")
    if not 0.0 <= map_confidence <= 1.0:
        raise ValueError(f"map_confidence must lie in [0, 1], got {map_confidence}")
    distance_term = 1.0 - math.exp(params.decay_rate * goal_distance)
    occupied = np.asarray(occupied_distances, dtype=float)
    k = int(occupied.size)
    map_term = float(map_confidence * np.exp(-occupied).mean()) if params.shaped and k else 0.0
    event_term = {Outcome.REACHED: params.reached_reward, Outcome.COLLIDED: params.collision_reward,
                  Outcome.TIMED_OUT: params.timeout_reward}.get(Outcome(event), 0.0)
    if event in (Outcome.REACHED, Outcome.COLLIDED):
        total = event_term  # the paper: the sparse reward replaces the dense one on these events
    else:
        total = params.dense_scale * (distance_term - map_term) + event_term
    return RewardTerms(total=total, distance_term=distance_term, map_term=map_term, event_term=event_term,
                       occupied_in_view=k)
