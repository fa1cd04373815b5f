"""pytest for the ROS-free cores: puts src/ on sys.path so a bare venv (no catkin build) runs them, all but
test_rbpf_map.py, which loads the mapper library of the catkin build."""

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "src"))

from rl_slam.sim.robot import ROSBOT  # noqa: E402
from rl_slam.sim.simulator import Simulator  # noqa: E402
from rl_slam.sim.world import parse_world  # noqa: E402


@pytest.fixture
def box_room():
    """A 4 x 3 m room with one box and one cylinder."""
    return parse_world({"name": "box_room", "size": [4.0, 3.0],
                        "boxes": [{"center": [1.0, 0.0], "size": [0.4, 0.6], "yaw": 0.3}],
                        "cylinders": [{"center": [-1.0, 0.8], "radius": 0.25}]}, "box_room")


@pytest.fixture
def make_sim():
    created = []

    def make(world, robot=ROSBOT, **kwargs):
        sim = Simulator(world, robot, **kwargs)
        created.append(sim)
        return sim

    yield make
    for sim in created:
        sim.close()
