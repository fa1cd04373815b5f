"""The cores must import without ROS: a stray `import rospy` (or of generated messages) fails here."""

import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"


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
