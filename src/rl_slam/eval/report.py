"""The reproduction report: the paper's tables and figures from the files of a reproduction folder, beside the
paper's numbers. Reads only files, so a report can be rebuilt (or tested on a fake folder) without training.

Folder layout (written by rl_slam.eval.reproduction):
    settings.json                          the settings, the command, and the wall time of each stage
    train/<reward>-seed<k>/episodes.csv    training log of each run (rl_slam.agent.train columns)
    eval/<approach>/<world>/summary.json   evaluation on the world's target list (approach: <reward>-seed<k>, baseline)
    eval/<approach>/<world>/episodes.csv
    eval_perfect_odometry/<reward>-seed<k>/<world>/...   the same without odometry drift (RL policies only)
    sequence/<approach>/sequence.csv       the target sequence driven in the sequence world
    figures/*.png, report.md               written here
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import platform
import re
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from rl_slam.process_cpu import cpu_model

REWARDS = ("standard", "shaped")
SHAPING_MAPS = {"rbpf": "the live map of the RBPF mapper core (`RbpfMap`, config/mapper.yaml)",
                "ground-truth": "the ground-truth map (P = 1)"}
BASELINE = "baseline"
LABELS = {"standard": "RL (standard reward)", "shaped": "RL & SLAM (shaped reward)",
          BASELINE: "baseline (A* + DWA, known map)"}
PAPER_LABELS = {"standard": "RL", "shaped": "RL & SLAM", BASELINE: "move_base (DWA)"}
COLOURS = {"standard": "#c55a11", "shaped": "#2e75b6", BASELINE: "#548235"}
PAPER_RESULTS = {  # the paper's table: success ratio, actions mean, actions std
    "Env-1": {"standard": (0.68, 128.9, 183.8), "shaped": (0.93, 86.2, 68.1), BASELINE: (0.73, 104.2, 72.61)},
    "Env-2": {"standard": (0.61, 149.7, 208.9), "shaped": (0.84, 85.5, 68.9), BASELINE: (0.82, 109.6, 107.34)},
    "Env-3": {"standard": (0.31, 99.6, 115.5), "shaped": (0.76, 86.4, 101.2), BASELINE: (0.56, 75.2, 62.15)},
}
PAPER_CONVERGENCE_REDUCTION = 0.369
CONVERGENCE_LEVEL = 0.5
"""Convergence = the first training episode whose success rate over the last 100 episodes reaches this level; its
environment steps are the run's steps to converge (the same definition for both rewards)."""
RUN_NAME = re.compile(r"^(standard|shaped)-seed(\d+)$")
DRIFTING_DIR = "eval"
"""Evaluations with the simulator's drifting wheel odometry, where the policy's goal comes from (a real robot's)."""
PERFECT_ODOMETRY_DIR = "eval_perfect_odometry"
"""The RL policies' evaluations without odometry drift: the paper's condition (its Gazebo odometry was the true
pose). The baseline reads the true pose: it has only the one evaluation, in DRIFTING_DIR."""


def run_name(reward: str, seed: int) -> str:
    return f"{reward}-seed{seed}"


def read_training(csv_path: Path) -> Dict[str, np.ndarray]:
    """A training log as arrays: episode (from 1), agent_episodes (the agent's own so far, the baseline's
    demonstrations left out), env_steps, success_rate_100, collision_rate_100 (the agent's), collided."""
    with csv_path.open() as stream:
        rows = list(csv.DictReader(stream))
    if not rows:
        raise ValueError(f"{csv_path}: no episodes")
    return {"episode": np.array([int(r["episode"]) + 1 for r in rows]),
            "agent_episodes": np.cumsum([r.get("demonstrated") != "1" for r in rows]),
            "env_steps": np.array([int(r["env_steps"]) for r in rows]),
            "success_rate_100": np.array([float(r["success_rate_100"]) for r in rows]),
            "collision_rate_100": np.array([float(r["collision_rate_100"]) for r in rows]),
            "collided": np.array([r["outcome"] == "collided" for r in rows])}


def steps_to_converge(log: Dict[str, np.ndarray], level: float = CONVERGENCE_LEVEL) -> Optional[int]:
    """Environment steps at the first episode (from the agent's 100th on) whose rate of success over the agent's
    last 100 episodes reaches `level`."""
    reached = np.flatnonzero((log["success_rate_100"] >= level) & (log["agent_episodes"] >= 100))
    return int(log["env_steps"][reached[0]]) if len(reached) else None


def _mean_std(values: Sequence[float]) -> Tuple[float, float]:
    array = np.asarray(values, dtype=float)
    return float(array.mean()), float(array.std())


Evaluations = Dict[str, Dict[str, List[Tuple[Optional[int], Dict[str, Any]]]]]
"""approach -> world -> [(seed, or None for the baseline, summary.json)]"""


class ReproductionResults:
    """Everything in a reproduction folder, grouped by approach, world and seed."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        settings_path = self.root / "settings.json"
        if not settings_path.is_file():
            raise ValueError(f"{self.root}: not a reproduction folder (no settings.json)")
        self.settings: Dict[str, Any] = json.loads(settings_path.read_text())
        self.training: Dict[str, Dict[int, Dict[str, np.ndarray]]] = {r: {} for r in REWARDS}
        # Only the seeds of the command that wrote settings.json: a folder may hold a run started and stopped by
        # an earlier command with more seeds.
        wanted = self.settings.get("seeds")
        for path in sorted((self.root / "train").glob("*/episodes.csv")):
            match = RUN_NAME.match(path.parent.name)
            if match and (wanted is None or int(match.group(2)) in wanted):
                self.training[match.group(1)][int(match.group(2))] = read_training(path)
        self.evaluation, self.episodes = self._read_evaluations(DRIFTING_DIR)
        self.perfect_odometry, _ = self._read_evaluations(PERFECT_ODOMETRY_DIR)
        self.worlds: List[str] = list(self.settings.get("worlds", sorted(
            {w for per_world in self.evaluation.values() for w in per_world})))

    def seeds(self, reward: str) -> List[int]:
        return sorted(self.training[reward])

    def _read_evaluations(self, folder: str) -> Tuple[Evaluations, Dict[Tuple[str, str], List[Dict[str, str]]]]:
        """The summaries under root/folder as evaluation[approach][world] -> [(seed or None, summary)], and every
        episode row per (approach, world)."""
        evaluation: Evaluations = {a: {} for a in REWARDS + (BASELINE,)}
        episodes: Dict[Tuple[str, str], List[Dict[str, str]]] = {}
        for path in sorted((self.root / folder).glob("*/*/summary.json")):
            approach, world = path.parent.parent.name, path.parent.name
            match = RUN_NAME.match(approach)
            key, seed = (match.group(1), int(match.group(2))) if match else (approach, None)
            if key not in evaluation:
                continue
            evaluation[key].setdefault(world, []).append((seed, json.loads(path.read_text())))
            with (path.parent / "episodes.csv").open() as stream:
                episodes.setdefault((key, world), []).extend(csv.DictReader(stream))
        return evaluation, episodes


# --- tables ------------------------------------------------------------------------------------------------------


def _success_ratios(evaluation: Evaluations, approach: str, world: str) -> List[float]:
    """Success ratios in seed order (the baseline's single run: one)."""
    entries = sorted(evaluation[approach].get(world, []), key=lambda e: (e[0] is None, e[0]))
    return [s["success_ratio"] for _, s in entries]


def success_table(results: ReproductionResults) -> List[str]:
    lines = ["| world | approach | ours: success (mean ± std over seeds) | per seed | ours without odometry drift "
             "(the paper's condition), per seed | paper |", "| --- | --- | --- | --- | --- | --- |"]
    for world in results.worlds:
        for approach in REWARDS + (BASELINE,):
            ratios = _success_ratios(results.evaluation, approach, world)
            paper = PAPER_RESULTS.get(world, {}).get(approach)
            paper_text = f"{paper[0]:.0%}" if paper else "–"
            perfect = _success_ratios(results.perfect_odometry, approach, world)
            if approach == BASELINE:
                perfect_text = "reads the true pose"
            elif perfect:
                mean, std = _mean_std(perfect)
                perfect_text = (f"**{mean:.1%} ± {std:.1%}** ({', '.join(f'{r:.0%}' for r in perfect)})"
                                if len(perfect) > 1 else f"**{mean:.0%}**")
            else:
                perfect_text = "not evaluated"
            if not ratios:
                lines.append(f"| {world} | {LABELS[approach]} | not evaluated | | {perfect_text} | {paper_text} |")
                continue
            mean, std = _mean_std(ratios)
            ours = f"**{mean:.1%} ± {std:.1%}**" if len(ratios) > 1 else f"**{mean:.0%}**"
            per_seed = ", ".join(f"{r:.0%}" for r in ratios) if len(ratios) > 1 else "1 run"
            lines.append(f"| {world} | {LABELS[approach]} | {ours} | {per_seed} | {perfect_text} | {paper_text} |")
    return lines


def actions_table(results: ReproductionResults) -> List[str]:
    lines = ["| world | approach | ours: actions (successful episodes, all seeds) | collisions / time-outs "
             "(per 100, mean) | paper |", "| --- | --- | --- | --- | --- |"]
    for world in results.worlds:
        for approach in REWARDS + (BASELINE,):
            entries = results.evaluation[approach].get(world, [])
            paper = PAPER_RESULTS.get(world, {}).get(approach)
            paper_text = f"{paper[1]:.1f} ± {paper[2]:.1f}" if paper else "–"
            if not entries:
                lines.append(f"| {world} | {LABELS[approach]} | not evaluated | | {paper_text} |")
                continue
            actions = [int(r["actions"]) for r in results.episodes[(approach, world)] if r["outcome"] == "reached"]
            ours = f"{np.mean(actions):.1f} ± {np.std(actions):.1f}" if actions else "no success"
            collisions = np.mean([100 * s["collisions"] / s["episodes"] for _, s in entries])
            timeouts = np.mean([100 * s["timeouts"] / s["episodes"] for _, s in entries])
            lines.append(f"| {world} | {LABELS[approach]} | {ours} | {collisions:.1f} / {timeouts:.1f} | "
                         f"{paper_text} |")
    return lines


def convergence_lines(results: ReproductionResults) -> List[str]:
    """Steps to converge per run, their mean per reward, and the shaped reward's reduction against the paper's."""
    lines = [f"Convergence: the environment steps at the first training episode (from the agent's 100th) whose "
             f"success rate over the agent's last 100 episodes (the baseline's demonstrations left out) reaches "
             f"{CONVERGENCE_LEVEL:.0%}.", "",
             "| reward | steps to converge, per seed | mean | collisions during training (mean per run) |",
             "| --- | --- | --- | --- |"]
    means: Dict[str, Optional[float]] = {}
    for reward in REWARDS:
        logs = results.training[reward]
        steps = {seed: steps_to_converge(log) for seed, log in sorted(logs.items())}
        reached = [s for s in steps.values() if s is not None]
        means[reward] = float(np.mean(reached)) if reached and len(reached) == len(steps) else None
        per_seed = ", ".join(f"seed {k}: {'not reached' if s is None else f'{s:,}'}" for k, s in steps.items())
        collisions = np.mean([log["collided"].sum() for log in logs.values()]) if logs else math.nan
        mean_text = f"{means[reward]:,.0f}" if means[reward] is not None else "–"
        lines.append(f"| {LABELS[reward]} | {per_seed or 'no runs'} | {mean_text} | {collisions:.0f} |")
    lines.append("")
    if means["standard"] and means["shaped"] is not None:
        reduction = 1.0 - means["shaped"] / means["standard"]
        lines.append(f"The shaped reward converges in **{abs(reduction):.1%} {'fewer' if reduction >= 0 else 'more'}"
                     f"** environment steps than the standard one (the paper: {PAPER_CONVERGENCE_REDUCTION:.1%} "
                     "fewer).")
    else:
        lines.append("No reduction can be given: a run did not reach the level within its budget.")
    return lines


def spread_lines(results: ReproductionResults, evaluation: Evaluations) -> List[str]:
    """Whether the shaped reward's seed spread lies above the standard one's, world by world."""
    lines = []
    for world in results.worlds:
        shaped = _success_ratios(evaluation, "shaped", world)
        standard = _success_ratios(evaluation, "standard", world)
        if not shaped or not standard:
            continue
        if len(shaped) < 2 or len(standard) < 2:
            lines.append(f"- {world}: shaped {np.mean(shaped):.0%}, standard {np.mean(standard):.0%}: one seed, no "
                         "spread to compare.")
            continue
        separated = min(shaped) > max(standard)
        lines.append(f"- {world}: shaped {min(shaped):.0%}–{max(shaped):.0%}, standard {min(standard):.0%}–"
                     f"{max(standard):.0%}: {'no overlap' if separated else 'the spreads overlap'}.")
    return lines


# --- figures -----------------------------------------------------------------------------------------------------


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _band_plot(results: ReproductionResults, x_key: str, y_key: str, xlabel: str, ylabel: str, path: Path,
               level: Optional[float] = None) -> Path:
    """Each reward's mean over seeds, with the band between the lowest and highest seed, on a common x grid."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.8), dpi=100)
    for reward in REWARDS:
        logs = list(results.training[reward].values())
        if not logs:
            continue
        end = min(log[x_key][-1] for log in logs)
        grid = np.linspace(min(log[x_key][0] for log in logs), end, 400)
        curves = np.array([np.interp(grid, log[x_key], log[y_key]) for log in logs])
        ax.plot(grid, curves.mean(axis=0), color=COLOURS[reward], lw=1.3,
                label=f"{LABELS[reward]} ({len(logs)} seed{'s' if len(logs) > 1 else ''})")
        if len(logs) > 1:
            ax.fill_between(grid, curves.min(axis=0), curves.max(axis=0), color=COLOURS[reward], alpha=0.2, lw=0)
    if level is not None:
        ax.axhline(level, color="grey", lw=0.8, ls="--", label=f"convergence level ({level:.0%})")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, 1)
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _results_bar_plot(results: ReproductionResults, path: Path) -> Path:
    """Success per world and approach: ours (mean, seed range as error bar) beside the paper's, hatched."""
    plt = _pyplot()
    approaches = REWARDS + (BASELINE,)
    fig, ax = plt.subplots(figsize=(7.5, 3.8), dpi=100)
    width = 0.13
    for i, approach in enumerate(approaches):
        for j, world in enumerate(results.worlds):
            x = j + (i - 1) * 2 * width
            ratios = _success_ratios(results.evaluation, approach, world)
            if ratios:
                mean = float(np.mean(ratios))
                ax.bar(x - width / 2, mean, width, color=COLOURS[approach],
                       yerr=[[mean - min(ratios)], [max(ratios) - mean]] if len(ratios) > 1 else None,
                       capsize=2, label=f"{LABELS[approach]} (ours)" if j == 0 else None)
            perfect = _success_ratios(results.perfect_odometry, approach, world)
            if perfect:
                ax.plot(x - width / 2, np.mean(perfect), marker="D", markersize=4, color="black", ls="none",
                        label="ours without odometry drift" if i == 0 and j == 0 else None)
            paper = PAPER_RESULTS.get(world, {}).get(approach)
            if paper:
                ax.bar(x + width / 2, paper[0], width, color="white", edgecolor=COLOURS[approach], hatch="///",
                       label=f"{PAPER_LABELS[approach]} (paper)" if j == 0 else None)
    ax.set_xticks(range(len(results.worlds)))
    ax.set_xticklabels(results.worlds)
    ax.set_ylabel("success ratio (100 targets)")
    ax.set_ylim(0, 1.05)
    ax.grid(True, axis="y", lw=0.3, alpha=0.6)
    ax.legend(fontsize=7, ncol=2, loc="lower left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _trajectory_figure(results: ReproductionResults, world_name: str, path: Path) -> Tuple[Optional[Path], List[str]]:
    """Every approach's trajectory on the sequence, in one picture; and a line per approach on how it went."""
    from rl_slam.sim.render import render_world
    from rl_slam.sim.world import load_world

    from .runner import read_sequence_csv

    trajectories, goals, notes = {}, None, []
    for folder in sorted((results.root / "sequence").glob("*")):
        if not (folder / "sequence.csv").is_file():
            continue
        poses, _ = read_sequence_csv(folder / "sequence.csv")
        summary = json.loads((folder / "sequence.json").read_text())
        goals = summary["goals"]
        match = RUN_NAME.match(folder.name)
        label = f"{LABELS[match.group(1)]}, seed {match.group(2)}" if match else LABELS.get(folder.name, folder.name)
        trajectories[f"{label}: {summary['reached']}/{len(goals)} goals"] = poses[:, :2]
        notes.append(f"- {label}: reached {summary['reached']} of {len(goals)} goals "
                     f"({', '.join(summary['outcomes'])}), {sum(summary['actions'])} actions, "
                     f"{summary['path_length_m']:.1f} m.")
    if not trajectories:
        return None, []
    world = load_world(world_name)
    robot_radius = results.settings.get("robot_radius")
    render_world(world, path, robot_radius, trajectories=trajectories, waypoints=goals,
                 title=f"{world.name}: a sequence of {len(goals)} targets, driven map-less")
    return path, notes


# --- the report --------------------------------------------------------------------------------------------------


def machine_lines() -> List[str]:
    versions = {"python": platform.python_version()}
    for module in ("numpy", "torch", "pybullet", "gymnasium", "matplotlib"):
        try:
            versions[module] = metadata.version(module)
        except metadata.PackageNotFoundError:
            versions[module] = "not installed"
    cpu = f"{os.cpu_count()} x {cpu_model()}"
    debian = Path("/etc/debian_version")
    system = f"{platform.system()} {platform.release()}" + (
        f", Debian {debian.read_text().strip()}" if debian.is_file() else "")
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).resolve().parent,
                                capture_output=True, text=True, timeout=10).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        commit = "unknown"
    # The report may be rebuilt (--report-only) elsewhere than the training ran: this is the writer's machine.
    return [f"- machine that wrote this report: {cpu}; {system}",
            "- versions: " + ", ".join(f"{k} {v}" for k, v in versions.items()) + f"; rl_slam commit {commit}"]


def _duration(seconds: float) -> str:
    hours, rest = divmod(int(round(seconds)), 3600)
    return f"{hours} h {rest // 60:02d} min" if hours else f"{rest // 60} min {rest % 60:02d} s"


def _ddpg_changes(ddpg: Dict[str, Any]) -> str:
    """The run's DDPG parameters that are not the paper's, as 'name value (paper: value)'."""
    from rl_slam.agent.params import DDPGParams

    paper = dataclasses.asdict(DDPGParams())
    changes = [f"{k} {v} (paper: {paper[k]})" for k, v in ddpg.items() if k in paper and paper[k] != v]
    return "differing from the paper's in " + ", ".join(changes) if changes else "the paper's"


def _training_times(root: Path) -> Dict[str, float]:
    times = {}
    for path in sorted((root / "train").glob("*/result.json")):
        seconds = json.loads(path.read_text()).get("train_s")
        if seconds is not None:
            times[path.parent.name] = float(seconds)
    return times


def write_report(root: Path) -> Path:
    """Writes root/figures/*.png and root/report.md from the folder's files; returns the report's path."""
    from rl_slam.reward.landscape import FIGURE_3_GOAL, write_reward_landscape
    from rl_slam.sim.render import render_world
    from rl_slam.sim.world import load_world

    results = ReproductionResults(root)
    settings = results.settings
    figures = results.root / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    _band_plot(results, "episode", "collision_rate_100", "episode", "collision ratio (last 100 episodes)",
               figures / "collision_ratio.png")
    _band_plot(results, "env_steps", "success_rate_100", "environment steps", "success rate (last 100 episodes)",
               figures / "success_rate.png", CONVERGENCE_LEVEL)
    _results_bar_plot(results, figures / "success_by_world.png")
    training_world = load_world(settings.get("train_world", "Env-1"))
    write_reward_landscape(training_world, FIGURE_3_GOAL, figures / "reward_landscape.png",
                           settings.get("landscape_resolution", 0.05))
    for name in results.worlds:
        render_world(load_world(name), figures / f"world_{name}.png", settings.get("robot_radius"))
    sequence_world = settings.get("sequence_world", "Env-3")
    trajectory, sequence_notes = _trajectory_figure(results, sequence_world,
                                                    figures / f"trajectories_{sequence_world}.png")

    seeds = {reward: results.seeds(reward) for reward in REWARDS}
    perfect_spreads = spread_lines(results, results.perfect_odometry)
    stages = settings.get("stage_wall_time_s", {})
    shaping_map = settings.get("shaping_map", "ground-truth")  # folders made before the setting used the true map
    lines = [f"# Reproduction of Botteghi et al., {settings.get('created', '')}", "",
             f"Made by `{settings.get('command', 'rosrun rl_slam reproduce')}`.", "",
             f"Training: {settings.get('train_world', 'Env-1')}, {settings.get('steps', '?'):,} environment steps per "
             f"run, seeds {', '.join(map(str, seeds['shaped']))} (shaped) and "
             f"{', '.join(map(str, seeds['standard']))} (standard), DDPG parameters "
             f"`{Path(settings.get('config', '?')).name}` ({_ddpg_changes(settings.get('ddpg', {}))}), "
             f"the ROS-free environment with the shaped reward on {SHAPING_MAPS[shaping_map]}. Evaluation: map-less, "
             "on each world's "
             f"fixed list of {settings.get('eval_episodes', 100)} targets, at most {settings.get('max_actions', 300)} "
             "actions, success = goal reached without a collision; each policy with the simulator's drifting wheel "
             "odometry (the goal it sees comes from it), and without drift, the paper's condition (its Husarion "
             "robot ran in Gazebo, whose skid-steer plugin publishes the true pose as odometry); the baseline reads "
             "the true pose. The paper's numbers are its single runs.", "",
             "## Table 1: success ratio", "", *success_table(results), "",
             "![success by world](figures/success_by_world.png)", "",
             "Seed spreads, shaped against standard:", "",
             *(spread_lines(results, results.evaluation) or ["- no spread to compare"]), "",
             *(["Without odometry drift:", "", *perfect_spreads, ""] if perfect_spreads else []),
             "## Table 2: actions to the goal", "", *actions_table(results), "",
             "## Training: convergence and collisions", "", *convergence_lines(results), "",
             "![collision ratio](figures/collision_ratio.png)", "", "![success rate](figures/success_rate.png)", "",
             "## Reward landscape (Figure 3)", "", "![reward landscape](figures/reward_landscape.png)", "",
             "## Worlds", "", *[f"![{name}](figures/world_{name}.png)" for name in results.worlds], ""]
    if trajectory is not None:
        lines += ["## Trajectories on a target sequence", "", f"![trajectories](figures/{trajectory.name})", "",
                  *sequence_notes, ""]
    lines += ["## Run", "", *machine_lines()]
    if stages:
        lines.append("- wall time of the reproduce command: " + ", ".join(f"{k} {_duration(v)}" for k, v in
                                                                          stages.items())
                     + f"; total {_duration(sum(stages.values()))}")
    run_times = _training_times(results.root)
    if run_times:
        lines.append(f"- each training run (`train_s` of its result.json, {settings.get('jobs', 1)} at a time): "
                     + ", ".join(f"{name} {_duration(seconds)}" for name, seconds in run_times.items()))
    report = results.root / "report.md"
    report.write_text("\n".join(lines) + "\n")
    return report

