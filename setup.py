# Installs the Python package for catkin (catkin_python_setup); not for pip.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

PACKAGES = ["rl_slam", "rl_slam.agent", "rl_slam.baseline", "rl_slam.deploy", "rl_slam.env", "rl_slam.eval",
            "rl_slam.nodes", "rl_slam.reward", "rl_slam.sim"]
setup(**generate_distutils_setup(packages=PACKAGES, package_dir={"": "src"}))
