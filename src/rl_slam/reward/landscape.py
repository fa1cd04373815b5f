"""The dense reward over a room for one goal, like the paper's Figure 3: the standard reward, and the shaped one at
map confidence P = 0.5 and P = 1.0 (the true obstacle surfaces as the map; the robot facing the goal)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np

from rl_slam.env.map_source import GroundTruthMap
from rl_slam.sim.outcome import Outcome
from rl_slam.sim.world import World

from .params import RewardParams
from .reward_fn import compute_reward, occupied_cells_in_view

FIGURE_3_GOAL = (-1.6, 0.65)
"""m: the goal of the paper's Figure 3, in Env-1."""


def landscape(world: World, goal: Sequence[float], shaped: bool, confidence: float,
              resolution: float = 0.05) -> np.ndarray:
    """Reward of a running step at every free cell centre (NaN inside obstacles), rows along y."""
    params = RewardParams(shaped=shaped)
    cells = GroundTruthMap(world).occupied_cells()
    xs, ys = world.grid_centers(resolution)
    free = world.signed_distance(np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)).reshape(len(ys), len(xs)) > 0
    values = np.full((len(ys), len(xs)), np.nan)
    for row, y in enumerate(ys):
        for col, x in enumerate(xs):
            if not free[row, col]:
                continue
            pose = (x, y, math.atan2(goal[1] - y, goal[0] - x))
            distance = math.hypot(goal[0] - x, goal[1] - y)
            occupied = occupied_cells_in_view(cells, pose, params)
            values[row, col] = compute_reward(distance, Outcome.RUNNING, occupied, confidence, params).total
    return values


def write_reward_landscape(world: World, goal: Sequence[float], path: Path, resolution: float = 0.05) -> Path:
    """Three panels side by side on one colour scale: standard, shaped at P = 0.5, shaped at P = 1.0. Raises
    ValueError for a goal that is not finite, lies outside the room or inside an obstacle."""
    problem = world.point_problem("goal", goal)
    if problem is not None:
        raise ValueError(problem)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [("standard reward", landscape(world, goal, False, 1.0, resolution)),
              ("shaped, P = 0.5", landscape(world, goal, True, 0.5, resolution)),
              ("shaped, P = 1.0", landscape(world, goal, True, 1.0, resolution))]
    low = min(np.nanmin(v) for _, v in panels)
    hx, hy = world.half_extent
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), dpi=100)
    for ax, (title, values) in zip(axes, panels):
        image = ax.imshow(values, origin="lower", extent=(-hx, hx, -hy, hy), vmin=low, vmax=0.0, cmap="viridis")
        ax.plot(*goal, "o", color="black", ms=6)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("x (m)")
        ax.set_aspect("equal")
    axes[0].set_ylabel("y (m)")
    fig.colorbar(image, ax=axes, shrink=0.85, label="reward per step (robot facing the goal)")
    fig.suptitle(f"{world.name}: dense reward for the goal at ({goal[0]:g}, {goal[1]:g})", fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path
