"""Pictures of worlds: obstacles, the inflated free space, and optionally episodes, trajectories and the goals of a
sequence."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Iterable, Mapping, Optional, Sequence, Tuple

import numpy as np

from .episodes import FreeSpaceGrid
from .world import World


def render_world(world: World, path: Path, robot_radius: Optional[float] = None,
                 episodes: Iterable[Tuple[Sequence[float], Sequence[float]]] = (), title: Optional[str] = None,
                 trajectories: Mapping[str, np.ndarray] = {}, waypoints: Sequence[Sequence[float]] = ()) -> None:
    """Writes a PNG of the world; with robot_radius, shades where the robot's centre cannot go. trajectories:
    label -> (N, >= 2) driven x, y, one colour each with a legend, so that policies can be compared on one
    picture; waypoints: the goals of a sequence, numbered in visiting order."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.patches as patches
    import matplotlib.pyplot as plt
    from matplotlib.transforms import Affine2D

    hx, hy = world.half_extent
    t = world.wall_thickness
    fig, ax = plt.subplots(figsize=(6.4, 4.9), dpi=100)
    if robot_radius is not None:
        grid = FreeSpaceGrid(world, robot_radius)
        ax.imshow(~grid.free, origin="lower", extent=(-hx, hx, -hy, hy), cmap="Greys", alpha=0.18,
                  interpolation="nearest")
    for box in world.all_boxes():
        rect = patches.Rectangle((-box.size[0] / 2, -box.size[1] / 2), box.size[0], box.size[1], color="#44546a")
        rect.set_transform(Affine2D().rotate(box.yaw).translate(*box.center) + ax.transData)
        ax.add_patch(rect)
    for cylinder in world.cylinders:
        ax.add_patch(patches.Circle(cylinder.center, cylinder.radius, color="#c55a11"))
    for start, goal in episodes:
        ax.plot([start[0], goal[0]], [start[1], goal[1]], color="#2e75b6", lw=0.6, alpha=0.6)
        ax.plot(*start[:2], "o", color="#2e75b6", ms=3)
        ax.plot(*goal[:2], "*", color="#548235", ms=6)
    for index, (label, xy) in enumerate(trajectories.items()):
        xy, colour = np.asarray(xy, dtype=float), f"C{index % 10}"
        ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.2, label=label)
        ax.plot(xy[0, 0], xy[0, 1], "o", color=colour, ms=4)  # where it starts
    for number, goal in enumerate(waypoints, start=1):
        ax.plot(goal[0], goal[1], "*", color="#548235", ms=12)
        ax.annotate(str(number), (goal[0], goal[1]), xytext=(5, 5), textcoords="offset points", fontsize=9,
                    fontweight="bold")
    if trajectories:
        ax.legend(fontsize=8, loc="best")
    ax.set_xlim(-hx - t, hx + t)
    ax.set_ylim(-hy - t, hy + t)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_title(title or "\n".join(textwrap.wrap(f"{world.name}: {world.description}", 80)), fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
