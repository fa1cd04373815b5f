"""mapper_probe: how well and how cheaply the running mapper tracks the simulated robot.

    rosrun rl_slam mapper_probe [--duration 240]

Attaches to a running stack with the simulator bridge and the mapper (train.launch, sim.launch mapper:=true),
prints `mapper_probe: listening` once connected to all three topics, and,
until --duration seconds passed or the stack has been silent for 5 s, compares at every step the filter's pose
(mapper/map_correction composed with odom, what the reward server uses) with sim_bridge/ground_truth, and meters
the mapper's CPU time. Prints one line: steps, the fraction of scans the filter integrated, the mapper's CPU per
step, and the median, 95th percentile and maximum of the filter's and of odometry's position error.
"""

from __future__ import annotations

import argparse
import sys
import time

import rosgraph
import rospy
from nav_msgs.msg import Odometry

from rl_slam.eval.pose_error import PoseErrorLog
from rl_slam.msg import MapCorrection
from rl_slam.nodes.geometry import planar_pose
from rl_slam.nodes.graph import local_node_pids
from rl_slam.nodes.start import init_node
from rl_slam.process_cpu import process_cpu_seconds

SILENCE_S = 5.0
"""The stack counts as ended after this long without a correction."""
CONNECT_WAIT_S = 10.0
"""How long the publishers of its three topics may take to connect."""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=240.0, help="seconds of wall time to probe")
    parser.add_argument("--mapper", default="mapper", help="the mapper's node name")
    args = parser.parse_args(rospy.myargv()[1:])
    if not rosgraph.is_master_online():
        print(f"mapper_probe: no ROS master at {rosgraph.get_master_uri()}", file=sys.stderr)
        return 1
    init_node("mapper_probe", anonymous=True)
    pid = local_node_pids().get(args.mapper.lstrip("/"))
    if pid is None:
        print(f"mapper_probe: no node '{args.mapper}' on this machine", file=sys.stderr)
        return 1
    if process_cpu_seconds(pid) is None:
        print(f"mapper_probe: no CPU time of '{args.mapper}' (pid {pid}) in /proc", file=sys.stderr)
        return 1
    log = PoseErrorLog()
    subscribers = [rospy.Subscriber(topic, Odometry,
                                    lambda m, add=add: add(m.header.stamp.to_nsec(), planar_pose(m.pose.pose)),
                                    queue_size=1000)
                   for topic, add in (("sim_bridge/ground_truth", log.add_truth), ("odom", log.add_odometry))]
    subscribers.append(rospy.Subscriber("mapper/map_correction", MapCorrection,
                                        lambda m: log.add_correction(m.header.stamp.to_nsec(),
                                                                     (m.map_to_odom.x, m.map_to_odom.y,
                                                                      m.map_to_odom.theta),
                                                                     m.integrated), queue_size=1000))
    # Metering starts once every topic is connected: steps published before would go unseen but their CPU counted.
    deadline = time.monotonic() + CONNECT_WAIT_S
    while (unconnected := [s.name for s in subscribers if s.get_num_connections() == 0]):
        if rospy.is_shutdown() or time.monotonic() > deadline:
            print(f"mapper_probe: no publisher of {', '.join(unconnected)} within {CONNECT_WAIT_S:.0f} s: is a "
                  f"stack with sim_bridge and the mapper running?", file=sys.stderr)
            return 1
        time.sleep(0.05)
    print("mapper_probe: listening", flush=True)
    began, began_cpu = time.monotonic(), process_cpu_seconds(pid)
    ended, ended_cpu = began, began_cpu
    seen, last_news = 0, began
    while not rospy.is_shutdown() and time.monotonic() - began < args.duration:
        time.sleep(0.5)
        if log.corrections != seen:
            seen, last_news = log.corrections, time.monotonic()
        elif seen and time.monotonic() - last_news > SILENCE_S:
            break
        cpu = process_cpu_seconds(pid)
        if cpu is None:  # the mapper ended: its last reading stands
            break
        ended, ended_cpu = time.monotonic(), cpu
    summary = log.summary()
    if summary is None or began_cpu is None:
        print("mapper_probe: no step with ground truth, odometry and the mapper's correction: is a stack with "
              "sim_bridge and the mapper running?", file=sys.stderr)
        return 1
    cpu_s = ended_cpu - began_cpu
    print(f"mapper_probe: {summary['steps']} steps in {ended - began:.0f} s; "
          f"{summary['integrated']:.0%} of the scans integrated; mapper {1e3 * cpu_s / summary['steps']:.1f} ms CPU "
          f"per step ({cpu_s / max(ended - began, 1e-9):.0%} of a core); position error (m) median / p95 / max: "
          f"filter {summary['filter_median_m']:.3f} / {summary['filter_p95_m']:.3f} / {summary['filter_max_m']:.3f}, "
          f"odometry {summary['odometry_median_m']:.3f} / {summary['odometry_p95_m']:.3f} / "
          f"{summary['odometry_max_m']:.3f}")
    return 0
