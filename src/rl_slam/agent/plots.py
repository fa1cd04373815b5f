"""Training curves a person would rather look at than read: collision ratio per episode (the paper's figure),
success rate over environment steps, episode return."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import List


def write_training_plots(csv_path: Path, out_dir: Path, title: str = "") -> List[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with csv_path.open() as stream:
        rows = list(csv.DictReader(stream))
    if not rows:
        return []
    episode = [int(r["episode"]) + 1 for r in rows]
    steps = [int(r["env_steps"]) for r in rows]
    figures = [
        ("collision_ratio.png", episode, "collision_rate_100", "episode", "collision ratio (last 100 episodes)"),
        ("success_rate.png", steps, "success_rate_100", "environment steps", "success rate (last 100 episodes)"),
        ("episode_return.png", episode, "return", "episode", "episode return"),
    ]
    written = []
    for name, x, column, xlabel, ylabel in figures:
        fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=100)
        ax.plot(x, [float(r[column]) for r in rows], lw=1.0, color="#2e75b6")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(True, lw=0.3, alpha=0.6)
        if title:
            ax.set_title(title, fontsize=9)
        fig.tight_layout()
        fig.savefig(out_dir / name)
        plt.close(fig)
        written.append(out_dir / name)
    return written
