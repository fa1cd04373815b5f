# policy_navigator_node (navigate.launch) in charge on the realtime bridge, given Env-1's 100 evaluation targets
# through the move_base action by evaluate.launch, which judges each on the bridge's true pose.
#   bash nav_eval.sh NAME PORT GUARD [navigate.launch args...]     (results in /root/s26/nav_NAME)
name=$1 port=$2 guard=$3
shift 3
dir=/root/s26/nav_$name; mkdir -p "$dir"
cd /work/main && source tools/env.sh
export ROS_HOME=$dir/rh ROS_HOSTNAME=localhost ROS_MASTER_URI=http://localhost:$port
roslaunch -p "$port" rl_slam evaluate.launch planner:=move_base output_dir:="$dir/out" > "$dir/evaluate.log" 2>&1 &
eval_pid=$!
until rostopic list > /dev/null 2>&1; do sleep 0.5; done  # the master is up
roslaunch rl_slam navigate.launch policy:="$PWD/results/2026-12-20_train_launch_run6/actor.pt" use_sim_time:=true \
    collision_guard:="$guard" "$@" > "$dir/navigate.log" 2>&1 &
nav_pid=$!
wait $eval_pid; echo "evaluate exit $?" >> "$dir/evaluate.log"
kill -INT $nav_pid; wait $nav_pid
