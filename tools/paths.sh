# Where tools/setup.sh puts the Python environment and the catkin workspace: outside the checkout, because
# rosrun and roslaunch search the whole package folder for executables (a workspace inside it would be found
# twice, a venv inside it searched on every call). One folder per checkout, so clones do not share builds.
rl_slam_repo_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
rl_slam_state_dir="${RL_SLAM_STATE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/rl_slam/$(basename "$rl_slam_repo_dir")-$(printf '%s' "$rl_slam_repo_dir" | sha1sum | cut -c1-8)}"
rl_slam_venv_dir="$rl_slam_state_dir/venv"
rl_slam_workspace_dir="$rl_slam_state_dir/catkin_ws"
rl_slam_venv38_dir="$rl_slam_state_dir/venv38"
