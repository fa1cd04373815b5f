#!/usr/bin/env bash
# Installs what is missing (tools/setup.sh), then runs the main job. Extra arguments go to roslaunch,
# e.g. `bash tools/run.sh world:=Env-3 gui:=true`. Until training learns (README "Training"), the main job is the
# demo of the stack: the simulator driven by the demo driver, mapped live by mapper_node.
set -euo pipefail
repo_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$repo_dir/tools/setup.sh"
set +u
# shellcheck disable=SC1091
source "$repo_dir/tools/env.sh"
set -u
exec roslaunch rl_slam sim.launch mapper:=true "$@"
