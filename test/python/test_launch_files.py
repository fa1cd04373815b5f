"""Launch arguments reach the nodes' parameters: `roslaunch --dump-params` resolves a launch file without a master
or any node."""

import os
import subprocess
from pathlib import Path

import pytest
import yaml

ENV_SH = Path(__file__).resolve().parents[2] / "tools" / "env.sh"


def launch_params(tmp_path, launch_file, *arguments):
    command = f'source "{ENV_SH}" && exec roslaunch --dump-params rl_slam {launch_file} {" ".join(arguments)}'
    shell = subprocess.run(["bash", "-c", command], env={**os.environ, "ROS_HOME": str(tmp_path)},
                           capture_output=True, text=True, timeout=60)
    if shell.returncode != 0 and "devel/setup.bash" in shell.stderr:
        pytest.skip(f"tools/env.sh needs the set-up's workspace: {shell.stderr.strip()[-200:]}")
    assert shell.returncode == 0, shell.stderr[-2000:]
    return yaml.safe_load(shell.stdout)


def test_train_launch_sets_the_reward_decay_rate_only_when_given(tmp_path):
    assert "/reward_server/reward/decay_rate" not in launch_params(tmp_path, "train.launch")  # RewardParams' 0.25
    params = launch_params(tmp_path, "train.launch", "world:=Env-1-large", "robot:=jackal", "decay_rate:=0.16667")
    assert params["/reward_server/reward/decay_rate"] == pytest.approx(0.16667)
    assert (params["/sim_bridge/world"], params["/sim_bridge/robot"]) == ("Env-1-large", "jackal")


def test_train_launch_overrides_the_policys_speed_cap_only_when_given(tmp_path):
    assert "/ddpg_agent/ddpg/max_linear_speed" not in launch_params(tmp_path, "train.launch")  # the config's 0.25
    params = launch_params(tmp_path, "train.launch", "max_linear_speed:=0.375")
    assert params["/ddpg_agent/ddpg/max_linear_speed"] == pytest.approx(0.375)
