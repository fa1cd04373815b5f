#!/usr/bin/env bash
# Installs what is missing (tools/setup.sh), then runs the main job: training through ROS (train.launch: Env-1,
# shaped reward, seed 0) with the agent variant that learns here (config/ddpg_td3.yaml, README "Training"), for
# 200,000 environment steps, then the map-less evaluation. Extra arguments go to roslaunch and override these,
# e.g. `bash tools/run.sh reward:=standard seed:=1` or `bash tools/run.sh config:=$(rospack find rl_slam)/config/ddpg.yaml`
# for the paper's agent.
set -euo pipefail
repo_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$repo_dir/tools/setup.sh"
set +u
# shellcheck disable=SC1091
source "$repo_dir/tools/env.sh"
set -u
exec roslaunch rl_slam train.launch config:="$repo_dir/config/ddpg_td3.yaml" max_env_steps:=200000 "$@"
