# Installs the Python package for catkin (catkin_python_setup); not for pip.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["rl_slam", "rl_slam.sim", "rl_slam.nodes"], package_dir={"": "src"}))
