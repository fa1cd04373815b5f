"""The table of this folder's README from the evaluations in runs/ (each: the evaluator's summary.json,
episodes.csv and log lines, the navigator's goal log lines, its CPU share) and run 6's lockstep evaluation:
python3 tabulate.py"""
import csv
import json
import re
from pathlib import Path

HERE = Path(__file__).resolve().parent
RUNS = [("odom_0.2", "odom", 0.2), ("odom_0.15", "odom", 0.15), ("odom_0.1", "odom", 0.1),
        ("odom_0.1_r2", "odom (again)", 0.1), ("map_0.2", "map", 0.2), ("map_0.15", "map", 0.15),
        ("map_0.1", "map", 0.1), ("map_0.1_r2", "map (again)", 0.1)]
LOCKSTEP = HERE.parent / "2026-12-20_train_launch_run6" / "eval"


def rows(path):
    with path.open() as stream:
        return list(csv.DictReader(stream))


def actions(records):
    reached = [int(r["actions"]) for r in records if r["outcome"] == "reached"]
    return sum(reached) / len(reached) if reached else float("nan")


print("| `global_frame` | `goal_tolerance` (m) | success | collisions | time-outs | of which: succeeded > 0.2 m "
      "from the goal, guard stops, ended within 0.2 m of it | actions (reached) | navigator CPU (% of a core) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for name, frame, tolerance in RUNS:
    folder = HERE / "runs" / name
    summary = json.loads((folder / "summary.json").read_text())
    records = rows(folder / "episodes.csv")
    guard = (folder / "navigator.log").read_text().count("stopped before a collision")
    distances = [float(d) for d in re.findall(r"timed out after \d+ actions, ([0-9.]+) m from the goal",
                                               (folder / "evaluator.log").read_text())]
    near = str(sum(d <= 0.2 for d in distances)) if distances else "-"
    cpu = re.findall(r"navigator CPU ([0-9.]+)", (folder / "cpu.txt").read_text()) if (folder / "cpu.txt").exists() else []
    print(f"| {frame} | {tolerance} | {100 * summary['success_ratio']:.0f} % | {summary['collisions']} | "
          f"{summary['timeouts']} | {summary['planner_succeeded_off_goal']}, {guard}, {near} | {actions(records):.1f} | "
          f"{cpu[0] if cpu else '-'} |")
lockstep = json.loads((LOCKSTEP / "summary.json").read_text())
print(f"\nRun 6's lockstep evaluation (the bridge judges at 0.2 m of the true pose, drifting odometry): "
      f"{100 * lockstep['success_ratio']:.0f} %, {lockstep['collisions']} collisions, {lockstep['timeouts']} "
      f"time-outs, {actions(rows(LOCKSTEP / 'episodes.csv')):.1f} actions")
