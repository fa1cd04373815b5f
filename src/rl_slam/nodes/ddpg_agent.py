"""ddpg_agent_node: trains the DDPG agent on the ROS stack (RosNavEnv), validating its policy map-less on the way,
then evaluates the delivered and the last policy map-less (the delivered one also without odometry drift) and writes
OUTPUT_DIR/{episodes.csv, validations.csv, checkpoint.pt, actor.pt, actor_last.pt, summary.json, *.png}."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import rospy
import torch
from std_srvs.srv import Trigger

from rl_slam.agent.ddpg import CheckpointError, DDPGAgent, configure_torch
from rl_slam.agent.params import DDPGParams, load_params
from rl_slam.agent.plots import write_training_plots
from rl_slam.agent.train import train, write_json
from rl_slam.env.nav_env import observation_scale, speed_caps
from rl_slam.eval.runner import BaselinePolicy, evaluate_training_run
from rl_slam.eval.targets import targets_for
from rl_slam.eval.validation import PolicyValidator, ValidationSpec
from rl_slam.nodes import ros_params
from rl_slam.nodes.bridge_world import BridgeWorld
from rl_slam.nodes.graph import local_node_pids
from rl_slam.nodes.ros_env import RosNavEnv
from rl_slam.nodes.start import init_node
from rl_slam.process_cpu import CpuMeter, cpu_model
from rl_slam.sim.lidar import AGENT_LIDAR


GIL_SWITCH_INTERVAL_S = 0.0001


@dataclass(frozen=True)
class AgentNodeParams:
    episodes: int = 2000
    """Training episodes (the paper's 2000), counting those of a resumed run."""
    max_env_steps: int = 0
    """Also stop after the first episode that ends past this many environment steps (0: no step budget)."""
    max_train_minutes: float = 0.0
    """Also stop after the first episode that ends past this many minutes of training (0: no time budget). Where a
    run stops then depends on the machine's speed: the same seed gives the same run only without it."""
    output_dir: str = "~/.ros/rl_slam/train"
    """Where episodes.csv, checkpoint.pt, actor.pt, summary.json, the plots and tensorboard/ go."""
    seed: int = 0
    """Seeds the networks, the noise, the replay sampling and every episode."""
    resume: bool = False
    """Continue from output_dir/checkpoint.pt (a killed run) instead of starting over."""
    config: str = ""
    """DDPG hyper-parameter file (config/ddpg.yaml); empty: the paper's defaults. ~ddpg/<name> overrides one."""
    checkpoint_every: int = 100
    """Episodes between checkpoints (and one at the end)."""
    eval_episodes: int = 100
    """Pairs of the world's target list (worlds/targets/) in the final map-less evaluation."""
    eval_max_steps: int = 300
    """Actions per evaluation episode (the paper's 300)."""
    eval_seed: int = 0
    """Sensor and odometry noise of evaluation episode i: seed eval_seed + i."""
    validate_every: int = 20000
    """Environment steps between validations of the policy (0: none; actor.pt is then the last policy)."""
    validation_episodes: int = 100
    """Start/goal pairs of the validation, drawn with validation_seed: not the evaluation's targets."""
    validation_seed: int = 1
    """Seed of the validation's pairs (another than the world's target list's) and of its noise."""
    reset_mapper: bool = True
    """Call mapper/reset before training, so that every run maps its world from scratch."""

    def __post_init__(self) -> None:
        if self.max_train_minutes < 0:
            raise ValueError(f"~max_train_minutes must be >= 0 (0: no time budget), got {self.max_train_minutes}")
        for name in ("max_env_steps", "validate_every"):
            if getattr(self, name) < 0:
                raise ValueError(f"~{name} must be >= 0 (0: none), got {getattr(self, name)}")
        for name in ("episodes", "checkpoint_every", "eval_episodes", "eval_max_steps", "validation_episodes"):
            if getattr(self, name) < 1:
                raise ValueError(f"~{name} must be >= 1, got {getattr(self, name)}")


def _git_sha() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=Path(__file__).parent, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def main() -> None:
    init_node("ddpg_agent")
    try:
        p = ros_params.load(AgentNodeParams, "~", nested=("ddpg",))
        ddpg = ros_params.load(DDPGParams, "~ddpg", defaults=load_params(p.config or None))
        # The bridge's world and robot, which validation and evaluation simulate without ROS.
        world, robot, _ = BridgeWorld()()
    except (ros_params.ParamError, ValueError, OSError) as exc:
        rospy.logfatal("ddpg_agent: %s", exc)
        raise SystemExit(1)
    configure_torch()
    # The learner thread, the training loop and rospy's receiving threads take turns at the GIL: Python's default
    # 5 ms turn held the loop's step back behind the learner (README "Training": 77 against 70 steps/s).
    sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
    output_dir = Path(p.output_dir).expanduser()
    shaped = rospy.get_param("reward_server/reward/shaped", True)
    rospy.loginfo("ddpg_agent: %d episodes on %s, %s reward, seed %d, git %s, into %s", p.episodes, world.name,
                  "shaped" if shaped else "standard", p.seed, _git_sha() or "?", output_dir)
    rospy.loginfo("ddpg_agent: %s", ddpg)
    if p.reset_mapper and not p.resume:
        try:
            rospy.wait_for_service("mapper/reset", timeout=30.0)
            rospy.ServiceProxy("mapper/reset", Trigger)()
        except rospy.ROSException:
            rospy.logwarn("ddpg_agent: no mapper/reset service: the map is not reset")

    agent = DDPGAgent(44, ddpg, seed=p.seed,
                      observation_scale=observation_scale(AGENT_LIDAR, **speed_caps(ddpg)))
    # Validation and evaluation are map-less, on the ROS-free simulator core: the policy sees only laser, goal and
    # last action. The evaluation uses the world's fixed target list (the one `rosrun rl_slam evaluate` and the
    # baseline use); the validation, which chooses actor.pt, pairs of its own.
    targets = targets_for(world, robot).first(p.eval_episodes)
    cpu = CpuMeter(local_node_pids())
    validate = None
    if p.validate_every > 0:
        if p.validation_seed == targets.seed:
            rospy.logfatal("ddpg_agent: ~validation_seed %d is the seed of the evaluation's targets: choose another",
                           p.validation_seed)
            raise SystemExit(1)
        validate = PolicyValidator(ValidationSpec(str(world.source), robot.name, shaped, ddpg, p.validation_episodes,
                                                  p.validation_seed, p.eval_max_steps),
                                   output_dir / "validation_queue")
    try:
        env = RosNavEnv(**speed_caps(ddpg), ground_truth=ddpg.demonstration_steps > 0)
        demonstrator = BaselinePolicy() if ddpg.demonstration_steps else None
        counters = train(env, agent, p.episodes, output_dir, p.seed, resume=p.resume, demonstrator=demonstrator,
                         checkpoint_every=p.checkpoint_every, log=rospy.loginfo, tensorboard=True,
                         max_env_steps=p.max_env_steps or None, validate=validate,
                         validate_every=p.validate_every, max_wall_time_s=p.max_train_minutes * 60 or None)
    except (CheckpointError, TimeoutError, ValueError, rospy.ROSException) as exc:
        # The last checkpoint stays: `resume:=true` continues from it once the cause is fixed.
        rospy.logfatal("ddpg_agent: %s", exc)
        raise SystemExit(1)
    finally:
        if validate is not None:
            validate.close()
    cpu_s = cpu.seconds(local_node_pids())  # nodes that registered after the start count all their time
    plots = write_training_plots(output_dir, f"{world.name}, {'shaped' if shaped else 'standard'} reward, "
                                             f"seed {p.seed}")

    evaluations = evaluate_training_run(output_dir, world, robot, targets, shaped, ddpg, p.eval_max_steps,
                                        p.eval_seed)
    evaluation = evaluations["eval"]
    timing = counters.get("time_s", {})
    summary = {"wall_time_s": round(counters["wall_time_s"], 1), "env_steps": counters["env_steps"],
               "episodes": counters["episodes"], "stopped_by": counters["stopped_by"],
               "steps_per_s": round(counters["env_steps"] / max(counters["wall_time_s"], 1e-9), 1),
               "time_breakdown": timing, "cpu_s": cpu_s, "cores": os.cpu_count(), "seed": p.seed,
               "reward": "slam" if shaped else "standard",
               "world": world.name, "robot": robot.name, "ddpg": {k: getattr(ddpg, k) for k in
                                                                  ddpg.__dataclass_fields__},
               **evaluations, "validations": counters["validations"], "validated": counters.get("validated"),
               "actor": str(output_dir / "actor.pt"),
               "plots": [str(x) for x in plots],
               "git": _git_sha(), "machine": platform.platform(), "cpu": cpu_model(), "torch": torch.__version__}
    write_json(output_dir / "summary.json", summary)
    actions = ("%.1f +- %.1f actions" % (evaluation["actions_mean"], evaluation["actions_std"])
               if evaluation["actions_mean"] is not None else "no success")
    rospy.loginfo("ddpg_agent: done in %.0f s, %d steps (%.0f steps/s), stopped by its %s budget; evaluation: "
                  "success %.0f %%, %s; without odometry drift (the paper's condition) %.0f %%; %s",
                  summary["wall_time_s"], counters["env_steps"], summary["steps_per_s"],
                  counters["stopped_by"].replace("_", " "), 100 * evaluation["success_ratio"], actions,
                  100 * evaluations["eval_perfect_odometry"]["success_ratio"], output_dir / "summary.json")
    rospy.loginfo("ddpg_agent: CPU seconds while training (%d cores x %.0f s): %s", os.cpu_count(),
                  summary["wall_time_s"], ", ".join("%s %.0f" % item for item in
                                                    sorted(cpu_s.items(), key=lambda item: -item[1])))
    validated = counters.get("validated")
    if validated is not None:
        rospy.loginfo("ddpg_agent: actor.pt is the policy at %d steps (%.0f %% on the validation's targets); the "
                      "last policy: %.0f %% on the evaluation's", validated["env_steps"],
                      100 * validated["success_ratio"], 100 * evaluations["eval_last"]["success_ratio"])
    rospy.signal_shutdown("training finished")
