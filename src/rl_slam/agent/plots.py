"""Training curves a person would rather look at than read: collision ratio per episode (the paper's figure),
success rate over environment steps (with the validations, where there were any), episode return."""

from __future__ import annotations

from pathlib import Path
from typing import List

from .train import read_csv_rows


def write_training_plots(run_dir: Path, title: str = "") -> List[Path]:
    """Plots of run_dir/episodes.csv (and run_dir/validations.csv) into run_dir; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_csv_rows(run_dir / "episodes.csv")
    if not rows:
        return []
    validations = read_csv_rows(run_dir / "validations.csv")
    episode = [int(r["episode"]) + 1 for r in rows]
    steps = [int(r["env_steps"]) for r in rows]
    demonstrated = [i for i, r in enumerate(rows) if r.get("demonstrated") == "1"]
    figures = [
        ("collision_ratio.png", episode, "collision_rate_100", "episode", "collision ratio (last 100 episodes)"),
        ("success_rate.png", steps, "success_rate_100", "environment steps", "success rate"),
        ("episode_return.png", episode, "return", "episode", "episode return"),
    ]
    written = []
    for name, x, column, xlabel, ylabel in figures:
        fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=100)
        ax.plot(x, [float(r[column]) for r in rows], lw=1.0, color="#2e75b6", label="training, last 100 episodes")
        if demonstrated:  # the rates are the agent's own: none while the baseline drove every episode
            ax.axvspan(x[0], x[demonstrated[-1]], color="#999999", alpha=0.2, lw=0,
                       label="the baseline's demonstrations")
        if column == "success_rate_100" and validations:
            ax.plot([int(v["env_steps"]) for v in validations], [float(v["success_ratio"]) for v in validations],
                    "o-", ms=4, lw=0.8, color="#c55a11", label="validation, policy without noise")
        if demonstrated or (column == "success_rate_100" and validations):
            ax.legend(fontsize=8, loc="lower right")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(True, lw=0.3, alpha=0.6)
        if title:
            ax.set_title(title, fontsize=9)
        fig.tight_layout()
        fig.savefig(run_dir / name)
        plt.close(fig)
        written.append(run_dir / name)
    return written
