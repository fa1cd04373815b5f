"""One-off: training success over the last 100 episodes against environment steps, session 28's snapshot runs
beside variants of them (the larger states of state_variants.py; session 32's reward constants). Labels that start
with "paper" are drawn solid, the variants dashed. Writes onset.png in the working directory.
usage: plot_onset.py LABEL=EPISODES.csv [LABEL=EPISODES.csv ...]"""
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

figure, axes = plt.subplots(figsize=(8, 4.5))
for argument in sys.argv[1:]:
    label, path = argument.split("=", 1)
    rows = list(csv.DictReader(open(path)))
    axes.plot([int(r["env_steps"]) / 1000 for r in rows], [100 * float(r["success_rate_100"]) for r in rows],
              label=label, linestyle="-" if label.startswith("paper") else "--")
axes.set_xlabel("environment steps (thousands)")
axes.set_ylabel("training success, last 100 episodes (%)")
axes.set_title("Env-1, shaped reward on the live RBPF map, config/ddpg_td3.yaml")
axes.set_ylim(0, 100)
axes.grid(alpha=0.3)
axes.legend()
figure.tight_layout()
figure.savefig("onset.png", dpi=110)
