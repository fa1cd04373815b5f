"""Launch files that end by themselves, run by a test on a master of their own: a free port, a fresh ROS_HOME."""

import os
import shutil
import socket
import subprocess
import tempfile


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def roslaunch(launch_file, args, timeout):
    """`roslaunch rl_slam LAUNCH_FILE ARGS...` on a new master: its CompletedProcess, stdout and stderr together."""
    port = free_port()
    ros_home = tempfile.mkdtemp(prefix="own_master_home_")
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOSTNAME="localhost", ROS_HOME=ros_home)
    try:
        return subprocess.run(["roslaunch", "-p", str(port), "rl_slam", launch_file, *args], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    finally:
        shutil.rmtree(ros_home, ignore_errors=True)
