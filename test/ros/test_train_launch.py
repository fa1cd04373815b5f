#!/usr/bin/env python3
"""train.launch through ROS with a tiny budget: it writes its CSV, checkpoint, actor, plots and summary, a second run
with resume:=true continues the first (the mapper's filter included), and with repeatable:=true another run of the same seed repeats the first,
rewards included, all at a speed cap given to the launch; a ROS-free run's checkpoint goes on through ROS and back;
a corrupt checkpoint or a bad parameter ends the launch with a clear error."""

import contextlib
import csv
import io
import json
import re
import shutil
import tempfile
import unittest
from pathlib import Path

import rospkg
import rostest
import torch

from own_master import roslaunch  # test/ros/own_master.py
from rl_slam.env.rbpf_map import RbpfMap
from rl_slam.eval import training_run

TIMING_COLUMNS = ("wall_time_s", "steps_per_s")


def train(output_dir, episodes, resume, repeatable=False, timeout=180):
    return roslaunch("train.launch", [f"episodes:={episodes}", f"output_dir:={output_dir}",
                                      f"resume:={'true' if resume else 'false'}", "max_episode_steps:=60",
                                      "eval_episodes:=3", "validation_episodes:=2", "seed:=2",
                                      "max_linear_speed:=0.3",
                                      f"repeatable:={'true' if repeatable else 'false'}"], timeout)


def rows(output_dir):
    with (output_dir / "episodes.csv").open() as stream:
        return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in csv.DictReader(stream)]


class TrainLaunchTest(unittest.TestCase):
    def output_dir(self):
        path = Path(tempfile.mkdtemp(prefix="train_output_"))
        self.addCleanup(shutil.rmtree, path, ignore_errors=True)
        return path

    def test_a_corrupt_checkpoint_ends_the_launch_with_a_clear_error(self):
        output_dir = self.output_dir()
        (output_dir / "checkpoint.pt").write_bytes(b"not a checkpoint")
        run = train(output_dir, 3, resume=True, timeout=90)
        self.assertIn("checkpoint.pt: not a readable checkpoint", run.stdout, run.stdout[-3000:])
        self.assertEqual((output_dir / "checkpoint.pt").read_bytes(), b"not a checkpoint")  # nothing lost

    def test_a_bad_parameter_ends_the_launch_with_a_clear_error(self):
        run = roslaunch("train.launch", [f"output_dir:={self.output_dir()}", "eval_episodes:=0"], 90)
        self.assertIn("ddpg_agent: ~eval_episodes must be >= 1, got 0", run.stdout, run.stdout[-3000:])

    def test_train_then_resume(self):
        output_dir = self.output_dir()
        first = train(output_dir, 3, resume=False, repeatable=True)
        self.assertIn("ddpg_agent: done", first.stdout, first.stdout[-3000:])
        for name in ("episodes.csv", "checkpoint.pt", "actor.pt", "actor_last.pt", "validations.csv", "summary.json",
                     "collision_ratio.png", "success_rate.png", "episode_return.png"):
            self.assertTrue((output_dir / name).is_file(), name)
        summary = json.loads((output_dir / "summary.json").read_text())
        for key in ("wall_time_s", "env_steps", "episodes", "steps_per_s", "time_breakdown", "seed", "reward",
                    "world"):
            self.assertIn(key, summary)
        self.assertRegex(summary["cpu"], r"\(family \S+, model \S+; ")  # which CPU set the pace
        for key in ("success_ratio", "actions_mean", "actions_std", "collisions", "timeouts"):
            self.assertIn(key, summary["eval"])
        # CPU seconds of every node while training.
        self.assertGreaterEqual(set(summary["cpu_s"]), {"sim_bridge", "mapper", "reward_server", "ddpg_agent"})
        self.assertGreater(sum(summary["cpu_s"].values()), 0.0)
        self.assertEqual(summary["eval"]["episodes"], 3)  # the first 3 pairs of worlds/targets/Env-1.yaml
        self.assertEqual(summary["eval_last"]["episodes"], 3)
        # A tiny run validates once, at its end: actor.pt is then the last policy.
        self.assertEqual([v["env_steps"] for v in summary["validations"]], [summary["env_steps"]])
        self.assertEqual(summary["validated"], summary["validations"][0])
        self.assertFalse((output_dir / "validation_queue").exists())  # the validator's folder, removed at the end
        self.assertEqual(summary["eval"]["policy"], summary["eval_last"]["policy"])
        self.assertEqual((output_dir / "eval_last" / "episodes.csv").read_bytes(),  # eval's, copied
                         (output_dir / "eval" / "episodes.csv").read_bytes())
        # actor.pt again, without odometry drift: the same network, its own episodes.
        self.assertEqual(summary["eval_perfect_odometry"]["policy"], summary["eval"]["policy"])
        self.assertEqual(summary["eval_perfect_odometry"]["episodes"], 3)
        self.assertEqual((summary["eval"]["odometry"], summary["eval_perfect_odometry"]["odometry"]),
                         ("drifting", "perfect"))
        self.assertTrue((output_dir / "eval_perfect_odometry" / "episodes.csv").is_file())
        self.assertTrue((output_dir / "eval" / "episodes.csv").is_file())
        self.assertEqual(summary["episodes"], 3)
        self.assertEqual(summary["stopped_by"], "episodes")  # before the default step and time budgets
        self.assertEqual(summary["reward"], "slam")
        self.assertEqual(summary["ddpg"]["n_step"], 3)  # the launch's default agent is config/ddpg_td3.yaml's
        # ... with its speed cap from the launch; the validation and evaluations drive at it (or they would refuse).
        self.assertEqual(summary["ddpg"]["max_linear_speed"], 0.3)
        # The checkpoint keeps the mapper's filter (~get_state), for the resume below to give back (~set_state).
        checkpoint = torch.load(output_dir / "checkpoint.pt", weights_only=True)
        self.assertGreater(checkpoint["environment"].numel(), 10000)
        first_rows = rows(output_dir)
        self.assertEqual(len(first_rows), 3)
        self.assertEqual(int(first_rows[-1]["env_steps"]), summary["env_steps"])

        # The shaped reward's map term and the filter's pose come from the mapper, a process of its own: with
        # repeatable:=true the same seed must still give the same returns, however the processes were scheduled.
        repeat_dir = self.output_dir()
        repeat = train(repeat_dir, 3, resume=False, repeatable=True)
        self.assertIn("ddpg_agent: done", repeat.stdout, repeat.stdout[-3000:])
        self.assertEqual(rows(repeat_dir), first_rows)

        second = train(output_dir, 5, resume=True)
        self.assertIn("resumed from", second.stdout, second.stdout[-3000:])
        loaded = re.search(r"mapper_node: state loaded: (\d+) scans integrated", second.stdout)
        self.assertIsNotNone(loaded, second.stdout[-3000:])
        # The first run's map: each of its 3 episodes began with an integrated scan (the start's relocalization); a
        # new map would hold only the resumed run's probe step.
        self.assertGreaterEqual(int(loaded.group(1)), 3)
        resumed = rows(output_dir)
        self.assertEqual(len(resumed), 5)
        self.assertEqual(resumed[:3], first_rows)
        self.assertEqual(json.loads((output_dir / "summary.json").read_text())["episodes"], 5)

    def test_a_ros_free_run_goes_on_through_ros_and_back(self):
        # The same agent (train.launch's config and speed cap) trained ROS-free on RbpfMap, resumed by train.launch
        # (the filter goes to mapper_node), then resumed ROS-free again (mapper_node's filter goes to RbpfMap).
        output_dir = self.output_dir()
        config = Path(rospkg.RosPack().get_path("rl_slam")) / "config" / "ddpg_td3.yaml"

        def ros_free(steps, resume):
            log = io.StringIO()
            with contextlib.redirect_stdout(log):
                status = training_run.main(["--out", str(output_dir), "--steps", str(steps), "--seed", "2",
                                            "--config", str(config), "--ddpg", "max_linear_speed=0.3",
                                            "--eval-episodes", "1"] + (["--resume"] if resume else []))
            self.assertEqual(status, 0, log.getvalue()[-3000:])
            return log.getvalue()

        def scans_in_checkpoint():
            live_map = RbpfMap()
            try:
                live_map.load_state(torch.load(output_dir / "checkpoint.pt", weights_only=True)["environment"]
                                    .numpy().tobytes())
                return live_map.mapper.scans_integrated
            finally:
                live_map.close()

        ros_free(150, resume=False)
        ros_free_rows, ros_free_scans = rows(output_dir), scans_in_checkpoint()
        through_ros = train(output_dir, len(ros_free_rows) + 2, resume=True)
        self.assertIn("resumed from", through_ros.stdout, through_ros.stdout[-3000:])
        loaded = re.search(r"mapper_node: state loaded: (\d+) scans integrated", through_ros.stdout)
        self.assertIsNotNone(loaded, through_ros.stdout[-3000:])
        self.assertEqual(int(loaded.group(1)), ros_free_scans)
        ros_rows = rows(output_dir)
        self.assertEqual(len(ros_rows), len(ros_free_rows) + 2)
        self.assertEqual(ros_rows[:len(ros_free_rows)], ros_free_rows)
        ros_scans = scans_in_checkpoint()  # mapper_node's filter alone now
        self.assertGreater(ros_scans, ros_free_scans)

        back = ros_free(int(ros_rows[-1]["env_steps"]) + 50, resume=True)
        self.assertIn("resumed from", back)
        self.assertNotIn("not restored", back)
        self.assertEqual(rows(output_dir)[:len(ros_rows)], ros_rows)
        self.assertGreater(scans_in_checkpoint(), ros_scans)


if __name__ == "__main__":
    rostest.rosrun("rl_slam", "train_launch_test", TrainLaunchTest)
