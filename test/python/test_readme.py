"""Every parameter the nodes read is documented in the README as `~name (type, default: ...)`."""

import ast
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
README = (REPO / "README.md").read_text()

# (file, dataclass, parameter namespace of the node that loads it)
PARAMETER_CLASSES = [
    ("src/rl_slam/nodes/sim_bridge.py", "BridgeParams", "~"),
    ("src/rl_slam/sim/lidar.py", "LidarParams", "~scan/"),
    ("src/rl_slam/sim/lidar.py", "LidarParams", "~agent_scan/"),
    ("src/rl_slam/sim/odometry.py", "OdometryNoise", "~odometry/"),
    ("src/rl_slam/sim/navigation.py", "EpisodeParams", "~episode/"),
    ("src/rl_slam/reward/params.py", "RewardParams", "~reward/"),
    ("src/rl_slam/nodes/reward_server.py", "RewardServerParams", "~"),
    ("src/rl_slam/nodes/ddpg_agent.py", "AgentNodeParams", "~"),
    ("src/rl_slam/nodes/move_base_server.py", "MoveBaseServerParams", "~"),
    ("src/rl_slam/nodes/policy_navigator.py", "PolicyNavigatorParams", "~"),
    ("src/rl_slam/nodes/evaluator.py", "EvaluatorParams", "~"),
]


def dataclass_fields(path, name):
    tree = ast.parse((REPO / path).read_text())
    cls = next(node for node in ast.walk(tree) if isinstance(node, ast.ClassDef) and node.name == name)
    return [node.target.id for node in cls.body if isinstance(node, ast.AnnAssign)]


@pytest.mark.parametrize("path, name, namespace", PARAMETER_CLASSES)
def test_every_parameter_is_documented(path, name, namespace):
    fields = dataclass_fields(path, name)
    assert fields
    missing = [namespace + f for f in fields if not re.search(re.escape(f"`{namespace}{f}` ("), README)]
    assert not missing, f"undocumented parameters: {missing}"


def test_readme_opens_with_the_two_commands_ci_runs():
    ci = (REPO / ".ci" / "run").read_text()
    assert "bash tools/test.sh" in ci
    first_commands = re.findall(r"```(?:bash|sh)\n(.*?)```", README, re.S)[0]
    assert "bash tools/run.sh" in first_commands and "bash tools/test.sh" in first_commands


def test_every_mapper_parameter_is_documented():
    core_names = re.findall(r'\{\{"(\w+)", (?:true|false)\}', (REPO / "src/core/mapper_options.cc").read_text())
    node_names = re.findall(r'Read(?:Double)?\(nh, "(\w+)"', (REPO / "src/ros/param_loading.cc").read_text())
    names = core_names + node_names
    assert len(core_names) > 20 and len(node_names) > 5
    missing = [n for n in names if f"`~{n}`" not in README]
    assert not missing, f"undocumented mapper parameters: {missing}"
