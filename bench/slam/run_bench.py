#!/usr/bin/python3
"""Benchmark of the RBPF mapper on the shared Intel and ACES logs.

Runs rbpf_offline with its default parameters (30 particles on Intel and
ACES, 100 on Intel), scores trajectory.txt and trajectory_online.txt with
relations_error, and prints accuracy, ms per integrated scan (median, p95),
wall time and peak memory (from /usr/bin/time -v). Standard library only.

usage: bench/slam/run_bench.py [--bin DIR] [--data DIR] [--out DIR] [--runs intel30,intel100,aces30]
"""

import argparse
import os
import re
import shutil
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RUNS = {
    "intel30": ("intel", 30),
    "intel100": ("intel", 100),
    "aces30": ("aces", 30),
}


def find_binaries(explicit):
    candidates = [explicit] if explicit else [
        os.environ.get("RL_SLAM_BIN_DIR", ""),
        os.path.join(REPO, ".catkin_ws", "devel", "lib", "rl_slam"),
        os.path.join(REPO, "..", "devel", "lib", "rl_slam"),
    ]
    for directory in candidates:
        if directory and os.path.isfile(os.path.join(directory, "rbpf_offline")):
            return directory
    on_path = shutil.which("rbpf_offline")
    if on_path and not explicit:
        return os.path.dirname(on_path)
    sys.exit("run_bench: rbpf_offline not found; pass --bin DIR (the directory holding "
             "rbpf_offline and relations_error) or set RL_SLAM_BIN_DIR")


def parse_error(text):
    match = re.search(r"translational error\s+([\d.]+) \+- ([\d.]+) m \(max ([\d.]+) m\)", text)
    rotation = re.search(r"rotational error\s+([\d.]+) \+- ([\d.]+) deg", text)
    if not match or not rotation:
        sys.exit("run_bench: cannot parse relations_error output:\n" + text)
    return "%s +- %s m (max %s) / %s +- %s deg" % (match.group(1), match.group(2),
                                                 match.group(3), rotation.group(1),
                                                 rotation.group(2))


def run_one(name, dataset, particles, binaries, data_dir, out_root):
    log = os.path.join(data_dir, dataset, dataset + ".clf")
    relations = os.path.join(data_dir, dataset, dataset + ".relations")
    out_dir = os.path.join(out_root, name)
    os.makedirs(out_dir, exist_ok=True)
    command = ["/usr/bin/time", "-v", os.path.join(binaries, "rbpf_offline"), log, "--out",
               out_dir, "--particles", str(particles), "--quiet"]
    print("$ " + " ".join(command), flush=True)
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True)
    if result.returncode != 0:
        sys.exit("run_bench: %s failed:\n%s" % (name, result.stderr))
    timing = re.search(r"ms_per_integrated_scan median ([\d.]+) p95 ([\d.]+)", result.stdout)
    integrated = re.search(r"integrated_scans (\d+)", result.stdout)
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", result.stderr)
    memory = re.search(r"Maximum resident set size \(kbytes\): (\d+)", result.stderr)
    cpu = re.search(r"Percent of CPU this job got: (\d+)%", result.stderr)
    errors = {}
    for kind in ("trajectory", "trajectory_online"):
        scored = subprocess.run([os.path.join(binaries, "relations_error"),
                                 os.path.join(out_dir, kind + ".txt"), relations],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                universal_newlines=True)
        if scored.returncode != 0:
            sys.exit("run_bench: relations_error failed:\n" + scored.stdout)
        errors[kind] = parse_error(scored.stdout)
    return {
        "name": name,
        "integrated": integrated.group(1),
        "median_ms": timing.group(1),
        "p95_ms": timing.group(2),
        "wall": wall.group(1),
        "peak_mb": "%.0f" % (int(memory.group(1)) / 1024.0),
        "cpu": cpu.group(1) + "%",
        "final": errors["trajectory"],
        "online": errors["trajectory_online"],
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bin", help="directory with rbpf_offline and relations_error")
    parser.add_argument("--data", default=os.path.join(REPO, "..", "shared", "data", "slam"),
                        help="directory with intel/ and aces/ (default: ../shared/data/slam)")
    parser.add_argument("--out", default="/tmp/rl_slam_bench", help="output directory")
    parser.add_argument("--runs", default="intel30,aces30,intel100",
                        help="comma-separated subset of " + ",".join(RUNS))
    args = parser.parse_args()
    binaries = find_binaries(args.bin)
    names = [name for name in args.runs.split(",") if name]
    unknown = [name for name in names if name not in RUNS]
    if unknown:
        sys.exit("run_bench: unknown run(s) %s; choose from %s" % (unknown, ",".join(RUNS)))
    results = [run_one(name, *RUNS[name], binaries, args.data, args.out) for name in names]
    print()
    print("%-9s %6s %9s %8s %8s %7s %5s  %-42s  %s" % (
        "run", "scans", "median_ms", "p95_ms", "wall", "peak_MB", "cpu",
        "final error (trajectory.txt)", "online error (trajectory_online.txt)"))
    for r in results:
        print("%-9s %6s %9s %8s %8s %7s %5s  %-42s  %s" % (
            r["name"], r["integrated"], r["median_ms"], r["p95_ms"], r["wall"], r["peak_mb"],
            r["cpu"], r["final"], r["online"]))
    print("\nreference (GMapping, 30 particles, run here on Intel): 0.054 m / 2.2 deg final, "
          "0.119 m online, 67 ms median (p95 106) per processed scan, 184 s wall, 420 MB")


if __name__ == "__main__":
    main()
