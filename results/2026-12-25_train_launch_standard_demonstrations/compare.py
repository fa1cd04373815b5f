"""The figure compare.png: training success (the agent's own episodes, last 100) and validations over environment
steps of the main job on the slower machine, both rewards, without (runs 24, 25) and with (runs 26-30; seeds 0, 0,
1, 2, 1) the baseline's demonstrations in the first 10,000 steps.
Run from the package root: python results/2026-12-25_train_launch_standard_demonstrations/compare.py"""
import csv
from collections import deque
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

RESULTS = Path(__file__).resolve().parent.parent
RUNS = [("2026-12-25_train_launch_run24", "run 24: shaped, no demonstrations", "#a6a6a6", 0, "--"),
        ("2026-12-25_train_launch_standard_run4", "run 25: standard, no demonstrations", "#f4b183", 0, "--"),
        ("2026-12-25_train_launch_demonstrations", "run 26: shaped, 10,000 demonstrated steps", "#2e75b6", 10000, "-"),
        ("2026-12-25_train_launch_standard_demonstrations", "run 27: standard, 10,000 demonstrated steps",
         "#c55a11", 10000, "-"),
        ("2026-12-25_train_launch_demonstrations_seed1", "run 28: shaped, 10,000 demonstrated steps, seed 1",
         "#548235", 10000, "-"),
        ("2026-12-25_train_launch_demonstrations_seed2", "run 29: shaped, 10,000 demonstrated steps, seed 2",
         "#7030a0", 10000, "-"),
        ("2026-12-25_train_launch_standard_demonstrations_seed1", "run 30: standard, 10,000 demonstrated steps, seed 1",
         "#bf9000", 10000, "-")]


def agent_curve(folder, demonstration_steps):
    window, steps, rates = deque(maxlen=100), [], []
    with (RESULTS / folder / "episodes.csv").open() as stream:
        for row in csv.DictReader(stream):
            if int(row["env_steps"]) - int(row["steps"]) < demonstration_steps:
                continue  # the baseline's episode (run 26's CSV predates the `demonstrated` column)
            window.append(row["outcome"] == "reached")
            steps.append(int(row["env_steps"]))
            rates.append(sum(window) / len(window))
    return steps, rates


fig, ax = plt.subplots(figsize=(7.0, 3.8), dpi=100)
for folder, label, colour, demonstration_steps, style in RUNS:
    ax.plot(*agent_curve(folder, demonstration_steps), style, color=colour, lw=1.0, label=label)
    with (RESULTS / folder / "validations.csv").open() as stream:
        validations = list(csv.DictReader(stream))
    ax.plot([int(v["env_steps"]) for v in validations], [float(v["success_ratio"]) for v in validations], "o:",
            color=colour, ms=4, lw=0.8)
ax.set_xlabel("environment steps")
ax.set_ylabel("success (lines: training, last 100; dots: validations)")
ax.set_ylim(0, 1)
ax.grid(True, lw=0.3, alpha=0.6)
ax.legend(fontsize=8, loc="lower right")
ax.set_title("Env-1 through ROS, 52-minute budget, the slower machine", fontsize=9)
fig.tight_layout()
fig.savefig(Path(__file__).resolve().parent / "compare.png")
