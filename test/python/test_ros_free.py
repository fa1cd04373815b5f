"""The cores must import without ROS: a stray `import rospy` (or of generated messages) fails here."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
VENV38 = os.environ.get("RL_SLAM_VENV38")  # tools/env.sh sets it where tools/setup.sh made that environment


def test_cores_import_without_rospy():
    code = ("import sys; sys.path.insert(0, %r)\n"
            "for name in ('rospy', 'rosgraph', 'rl_slam.msg', 'rl_slam.srv', 'tf2_ros'): sys.modules[name] = None\n"
            "import rl_slam.sim.world, rl_slam.sim.simulator, rl_slam.sim.navigation, rl_slam.sim.render\n"
            "import rl_slam.deploy.scan_adapter, rl_slam.deploy.navigator\n" % str(SRC))
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def _python_files():
    return (list(SRC.rglob("*.py")) + list((SRC.parent / "scripts").iterdir())
            + list((SRC.parent / "test").rglob("*.py")) + list((SRC.parent / "tools").glob("*.py")))


def test_python_files_parse_as_python_3_8():
    import ast

    for path in _python_files():
        ast.parse(path.read_text(), filename=str(path), feature_version=(3, 8))


def test_python_files_use_nothing_newer_than_python_3_8():
    # The grammar check above misses the standard library (functools.cache, math.lcm, zip(strict=), dict | dict):
    # vermin knows which version brought each module, member, argument and operator (Noetic robots: Python 3.8).
    result = subprocess.run([sys.executable, "-c", "import sys, vermin; sys.exit(vermin.main())",
                             "--no-tips", "--violations", "--target=3.8-"] + [str(p) for p in _python_files()],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


# The test modules that import torch, directly or through rl_slam.agent: a new one fails the Python 3.8 run below
# until it is named here.
NEEDS_TORCH = {"test_agent.py", "test_eval_baseline.py", "test_learning.py", "test_reproduction.py", "test_train.py"}


def _torch_free_test_modules():
    here = Path(__file__).resolve()
    return sorted(p for p in here.parent.glob("test_*.py") if p != here and p.name not in NEEDS_TORCH)


@pytest.mark.skipif(not VENV38, reason="no Python 3.8 environment (tools/setup.sh says why)")
def test_torch_free_cores_pass_their_tests_on_python_3_8():
    # The two checks above read the code; this one runs it, on Noetic's interpreter with the last numpy, pybullet
    # and gymnasium releases for it (tools/requirements-py38.txt). Torch has no wheel for 3.8 here, so the agent's
    # tests stay out. PYTHONPATH holds the sources alone: the workspace's ROS packages are built for another Python.
    python = str(Path(VENV38) / "bin" / "python")
    modules = _torch_free_test_modules()
    assert {"test_deploy.py", "test_rbpf_map.py", "test_reward_fn.py"} <= {p.name for p in modules}
    env = dict(os.environ, PYTHONPATH=str(SRC))
    version = subprocess.run([python, "-c", "import sys; print(sys.version_info[:2])"], env=env,
                             capture_output=True, text=True)
    assert version.stdout.strip() == "(3, 8)", version.stdout + version.stderr
    result = subprocess.run([python, "-m", "pytest", "-q", "-p", "no:cacheprovider"] + [str(p) for p in modules],
                            env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-6000:] + result.stderr[-2000:]
