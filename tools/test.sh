#!/usr/bin/env bash
# Installs what is missing (tools/setup.sh), builds, then runs every test: gtest, rostest and pytest, through
# `catkin_make run_tests`. Exits non-zero if a test fails or if no test ran.
set -euo pipefail
repo_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$repo_dir/tools/setup.sh"
set +u
# shellcheck disable=SC1091
source "$repo_dir/tools/env.sh"
set -u
ROS_HOME=$(mktemp -d)
export ROS_HOME ROS_HOSTNAME=localhost
trap 'rm -rf "$ROS_HOME"' EXIT

cd "$rl_slam_workspace_dir"
rm -rf build/test_results
# -j1: test targets run one after the other, so that each runner's output stays in one piece.
catkin_make run_tests -DPYTHON_EXECUTABLE="$rl_slam_venv_dir/bin/python" -j1 2>&1 |
  grep -v -e '^-- ' -e '^\[ *[0-9]*%\]' -e '^Scanning' -e '^Built target' || true
echo
results=$(catkin_test_results build/test_results --all || true)
echo "$results" | grep -v -e '^Skipping' -e '^$'
summary=$(echo "$results" | tail -n 1)
# "Summary: 25 tests, 0 errors, 0 failures, 0 skipped"
read -r total errors failures skipped < <(echo "$summary" | sed -E 's/[^0-9]+/ /g')
failed=$((errors + failures))
passed=$((total - failed - skipped))
echo "tests: $passed passed, $failed failed, $skipped skipped"
if [ "$total" -eq 0 ]; then echo "test.sh: no test ran" >&2; exit 1; fi
[ "$failed" -eq 0 ]
