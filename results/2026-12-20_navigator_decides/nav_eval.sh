# policy_navigator_node (navigate.launch) deciding for itself when it has arrived: evaluate.launch judge:=planner
# gives Env-1's 100 targets through the move_base action to the realtime bridge, whose episodes then do not end at
# the goal, and counts a goal reached when the navigator succeeds with the true position within 0.2 m of it.
#   bash nav_eval.sh NAME PORT MAPPER EPISODES [navigate.launch args...]     (results in /root/s27/nav_NAME)
name=$1 port=$2 mapper=$3 episodes=$4
shift 4
dir=/root/s27/nav_$name; mkdir -p "$dir"
cd /work/main && source tools/env.sh
export ROS_HOME=$dir/rh ROS_HOSTNAME=localhost ROS_MASTER_URI=http://localhost:$port
roslaunch -p "$port" rl_slam evaluate.launch planner:=move_base judge:=planner mapper:="$mapper" \
    episodes:="$episodes" output_dir:="$dir/out" > "$dir/evaluate.log" 2>&1 &
eval_pid=$!
until rostopic list > /dev/null 2>&1; do sleep 0.5; done  # the master is up
roslaunch rl_slam navigate.launch policy:="$PWD/results/2026-12-20_train_launch_run6/actor.pt" use_sim_time:=true \
    "$@" > "$dir/navigate.log" 2>&1 &
nav_pid=$!
wait $eval_pid; echo "evaluate exit $?" >> "$dir/evaluate.log"
kill -INT $nav_pid; wait $nav_pid
