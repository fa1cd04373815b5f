#!/usr/bin/env bash
# Installs what is missing (tools/setup.sh), then runs the main job: `roslaunch rl_slam train.launch` with its
# defaults (Env-1, shaped reward, seed 0, the agent variant that learns here for 150,000 environment steps; README
# "Training"), then the map-less evaluation. Extra arguments go to roslaunch, e.g.
# `bash tools/run.sh reward:=standard seed:=1`.
set -euo pipefail
repo_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$repo_dir/tools/setup.sh"
set +u
# shellcheck disable=SC1091
source "$repo_dir/tools/env.sh"
set -u
exec roslaunch rl_slam train.launch "$@"
