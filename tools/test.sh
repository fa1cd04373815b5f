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
# The gtest executables first, on both cores (a build error stops here, with its log's tail).
catkin_make tests -DPYTHON_EXECUTABLE="$rl_slam_venv_dir/bin/python" -j2 >build/tests_build.log 2>&1 ||
  { tail -n 40 build/tests_build.log; echo "test.sh: building the tests failed, full log: $PWD/build/tests_build.log" >&2; exit 1; }
# Two test targets at a time, each one's output in one piece when it ends (--output-sync): pytest's two workers
# keep both cores busy, a rostest about one, so the ROS tests run beside pytest instead of after it.
catkin_make run_tests -DPYTHON_EXECUTABLE="$rl_slam_venv_dir/bin/python" -j2 --output-sync=target 2>&1 |
  grep -v -e '^-- ' -e '^\[ *[0-9]*%\]' -e '^Scanning' -e '^Built target' || true
echo
catkin_test_results build/test_results --all | grep -v -e '^Skipping' -e '^$' || true
# A rostest whose node died leaves no test cases, only a failed wrapper: catkin_test_results catches that one.
catkin_test_results build/test_results >/dev/null || { echo "test.sh: catkin_test_results reports failures" >&2; summary_failed=1; }
python3 "$repo_dir/tools/junit_summary.py" build/test_results || summary_failed=1
[ -z "${summary_failed:-}" ] || { echo "test.sh: failed (or no test ran)" >&2; exit 1; }
