#!/usr/bin/env bash
# Installs everything rl_slam needs on a fresh Debian 12 or 13 machine, as root, and builds a catkin
# workspace around this checkout. Idempotent: each step is skipped when its result is already there.
#
#   bash tools/setup.sh            # install + build; prints the file to source
#
# Results, in a folder per checkout (tools/paths.sh; ~/.cache/rl_slam/<checkout>-<hash>/, or $RL_SLAM_STATE_DIR):
#   venv/       Python environment that sees Debian's ROS (system site packages) + torch + pybullet
#   venv38/     Python 3.8 environment (numpy, pybullet; no ROS, no torch), where a Python 3.8 is found
#   catkin_ws/  catkin workspace whose src/rl_slam links to this checkout
set -euo pipefail

# shellcheck source=tools/paths.sh
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"
repo_dir=$rl_slam_repo_dir
venv_dir=$rl_slam_venv_dir
workspace_dir=$rl_slam_workspace_dir
stamp_dir="$rl_slam_state_dir/stamps"
mkdir -p "$stamp_dir"

log() { printf '[setup] %s\n' "$*"; }

debian_major=$(cut -d. -f1 /etc/debian_version)
case "$debian_major" in
  12|13) ;;
  trixie*) debian_major=13 ;;
  *) echo "setup.sh: Debian 12 or 13 is required, /etc/debian_version says '$(cat /etc/debian_version)'" >&2; exit 1 ;;
esac

# Debian packages. --no-install-recommends keeps it small, so the python3-*-msgs packages (the
# ros-*-msgs ones carry only .msg files), rosbash, gtest and the dynamic_reconfigure header lib are explicit.
apt_packages=(
  build-essential cmake pkg-config libeigen3-dev libgtest-dev
  ros-core-dev catkin catkin-lint rosbash tf2-tools
  libroscpp-dev librostest-dev libtf2-ros-dev libtf2-dev libtf2-geometry-msgs-dev
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  python3-rospy python3-rostest python3-rosunit python3-roslaunch python3-rosbag python3-rosnode python3-rostopic
  python3-rosservice python3-rosparam python3-rosgraph python3-tf2-ros python3-tf2-geometry-msgs
  ros-std-msgs python3-std-msgs ros-std-srvs python3-std-srvs libstd-srvs-dev
  ros-geometry-msgs python3-geometry-msgs ros-sensor-msgs python3-sensor-msgs
  ros-nav-msgs python3-nav-msgs ros-visualization-msgs python3-visualization-msgs
  ros-rosgraph-msgs python3-rosgraph-msgs ros-tf2-msgs python3-tf2-msgs
  python3-actionlib python3-actionlib-msgs python3-move-base-msgs
  python3-numpy python3-yaml python3-venv python3-dev python3-pip
)
if [ "$debian_major" = 13 ]; then
  # Python 3.13 has no torch wheel here: Debian's CPU torch. It multiplies through libblas.so.3, which without a
  # recommended package is the reference BLAS (an update 16x slower). OpenBLAS's pthread build, not its serial
  # one: training multiplies on two threads at once, and the serial build then gave wrong products (6 of 40,000,
  # off by up to 62; the pthread build none of 200,000). tools/env.sh keeps it to one thread per caller.
  apt_packages+=(python3-torch libopenblas0-pthread)
fi
apt_stamp="$stamp_dir/apt-$(printf '%s\n' "${apt_packages[@]}" | sha1sum | cut -c1-12)"
if [ ! -e "$apt_stamp" ]; then
  log "installing Debian packages (${#apt_packages[@]})"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${apt_packages[@]}" >/dev/null
  touch "$apt_stamp"
else
  log "Debian packages: already installed"
fi

# Python 3.8, the interpreter of Noetic's robots, where this machine has one (Debian packages none; pyenv may):
# a second venv, without ROS or torch, in which test_ros_free.py runs the torch-free cores' tests.
is_python38() { "$1" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 8))' 2>/dev/null; }
python38=""
for candidate in "${RL_SLAM_PYTHON38:-}" "$(command -v python3.8 || true)" \
                 "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.8.*/bin/python3.8; do
  if [ -n "$candidate" ] && is_python38 "$candidate"; then python38=$candidate; break; fi
done
venv38_dir=$rl_slam_venv38_dir
# Optional, so a Python 3.8 that cannot make it (no ensurepip, a wheel missing from the index) does not stop the
# set-up: it says so, leaves no half-made venv38 behind, and the test skips.
make_venv38() {
  if [ ! -x "$venv38_dir/bin/python" ]; then
    log "creating $venv38_dir ($python38)"
    "$python38" -m venv "$venv38_dir" || return 1
  fi
  local stamp="$stamp_dir/pip38-$(sha1sum "$repo_dir/tools/requirements-py38.txt" | cut -c1-12)"
  if [ -e "$stamp" ]; then log "Python 3.8 requirements: already installed"; return 0; fi
  log "installing the Python 3.8 requirements"
  "$venv38_dir/bin/python" -m pip install -qq -r "$repo_dir/tools/requirements-py38.txt" && touch "$stamp"
}
setup_venv38() {
  if [ -z "$python38" ]; then
    log "no Python 3.8 here (RL_SLAM_PYTHON38, python3.8, pyenv): test_ros_free.py skips its Python 3.8 run"
  elif ! make_venv38; then
    log "WARNING: no Python 3.8 environment from $python38 (above why); test_ros_free.py skips its Python 3.8 run"
    rm -rf "$venv38_dir"
  fi
}
# In the background, beside the main environment's installs below: each pip keeps one core busy (54 s and 92 s
# from nothing here). Its lines come out when it is done. In a process group of its own (set -m), so that a set-up
# that fails or is interrupted stops its pip too; the next run completes what it left.
venv38_log="$rl_slam_state_dir/venv38.log"
set -m
setup_venv38 >"$venv38_log" 2>&1 &
venv38_pid=$!
set +m
trap 'kill -- -"$venv38_pid" 2>/dev/null || true' EXIT

# Python environment on the system interpreter, which is the one Debian's ROS is built for.
if [ ! -x "$venv_dir/bin/python" ]; then
  log "creating $venv_dir (system site packages, so rospy and the msgs are visible)"
  /usr/bin/python3 -m venv --system-site-packages "$venv_dir"
fi
py="$venv_dir/bin/python"
pip_stamp="$stamp_dir/pip-$(sha1sum "$repo_dir/tools/requirements.txt" | cut -c1-12)-deb$debian_major"
if [ ! -e "$pip_stamp" ]; then
  if [ "$debian_major" = 12 ]; then
    # Python 3.11: the local CPU wheel of torch and pybullet's cp311 wheel.
    log "installing torch 2.13.0 (CPU) and the Python requirements"
    "$py" -m pip install -q torch==2.13.0
  else
    # Python 3.13: Debian's torch (with the packages above); pybullet has no cp313 wheel and is built from source
    # (~7 min).
    log "building pybullet from source"
    CFLAGS="-Wno-error=incompatible-pointer-types" "$py" -m pip install -q --no-binary pybullet pybullet
  fi
  "$py" -m pip install -q -r "$repo_dir/tools/requirements.txt"
  touch "$pip_stamp"
else
  log "Python requirements: already installed"
fi

wait "$venv38_pid"
trap - EXIT
cat "$venv38_log"

# Catkin workspace around this checkout, configured with the venv's interpreter (not pyenv's python3).
mkdir -p "$workspace_dir/src"
[ -L "$workspace_dir/src/rl_slam" ] || ln -sfn "$repo_dir" "$workspace_dir/src/rl_slam"
log "building the catkin workspace"
(
  cd "$workspace_dir"
  unset PYTHONPATH
  export PATH="$venv_dir/bin:/usr/bin:/bin:$PATH"
  catkin_make -DPYTHON_EXECUTABLE="$py" -DCMAKE_BUILD_TYPE=Release -j2 >"$workspace_dir/build.log" 2>&1 ||
    { tail -n 40 "$workspace_dir/build.log"; echo "setup.sh: catkin_make failed, full log: $workspace_dir/build.log" >&2; exit 1; }
)
log "ready: source $repo_dir/tools/env.sh"
