# Source this file for a shell where `rosrun rl_slam ...` and `roslaunch rl_slam ...` work, after
# `bash tools/setup.sh` (or either README command) has run:  source tools/env.sh
# shellcheck source=tools/paths.sh
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"
# shellcheck disable=SC1091
source "$rl_slam_workspace_dir/devel/setup.bash"
# The venv's python3 (it sees Debian's ROS) before pyenv's, for scripts whose shebang says python3.
export PATH="$rl_slam_venv_dir/bin:$PATH"
export ROS_HOSTNAME="${ROS_HOSTNAME:-localhost}"
# The Python 3.8 environment, where tools/setup.sh made one: test_ros_free.py runs the cores' tests in it.
if [ -x "$rl_slam_venv38_dir/bin/python" ]; then export RL_SLAM_VENV38="$rl_slam_venv38_dir"; fi
# One BLAS thread. torch keeps to one of its own (configure_torch), but an OpenBLAS built with threads (numpy's
# wheel; the libopenblas0-pthread that Debian 13's torch multiplies through) starts a thread per core that torch
# does not govern: on a busy 2-core machine an update then took 5x longer (README "What the set-up does").
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
