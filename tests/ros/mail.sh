#!/usr/bin/env bash
# The mail robot trained in-process delivers through ROS: its weights come from the training
# stages of scripts/mail-demo.sh (1: the guided data run, mail --train, with the demo's route;
# 2: mail_sensors on that run's labelled trace), then it runs 600 simulated seconds with
# --robot ros against ces_sim_node (lock-stepped, another seed): no collision, deliveries made.
# The run is made twice through ROS: the same run both times. The same run in-process is printed
# beside it.
#   mail.sh SIM_NODE MAIL MAIL_SENSORS OUT_DIR
# CES_ROS_MAIL_TRAIN: seconds of the guided data run (default 7200, the demo's).
source "$(dirname "$0")/ros_test_lib.sh"
node=$1 mail=$2 sensors=$3 out=$4
train=${CES_ROS_MAIL_TRAIN:-7200}
rm -rf "$out" && mkdir -p "$out"
start=$SECONDS
CES_GUIDE_WEAVE=1.5 CES_GUIDE_TURN_EVERY=5 timeout 400 "$mail" --train --time "$train" --seed 101 \
  --weights "$out/weights.json" --trace "$out/train.trace" --report "$out/train.json" ||
  fail "the guided data run exited with $?"
timeout 300 "$sensors" --train --seed 101 --weights "$out/weights.json" -- "$out/train.trace" 5 ||
  fail "mail_sensors exited with $?"
rm -f "$out/train.trace"
echo "trained in-process in $((SECONDS - start)) s ($train s guided run, then mail_sensors)"

timeout 120 "$mail" --time 600 --seed 202 --weights "$out/weights.json" --report "$out/sim.json" ||
  fail "the in-process run exited with $?"
ros_start_master "$out"
for run in ros ros_again; do
  ros_bg "$out/$run.node.log" "$node" "__name:=sim_$run" _seed:=202
  node_pid=$ros_last_pid
  ros_wait_topic /sonar
  start=$SECONDS
  timeout 300 "$mail" --robot ros --time 600 --seed 202 --weights "$out/weights.json" \
    --report "$out/$run.json" || fail "mail --robot ros exited with $?"
  echo "600 simulated seconds through ROS in $((SECONDS - start)) s"
  ros_stop "$node_pid"
done
# Lock-stepped, a program that honks and waits for the button gives the same run every time.
/usr/bin/python3 -c '
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
# "ros" counts messages, the last of which may or may not have arrived at the end
diff = [k for k in a if k not in ("wall_seconds", "real_time_factor", "ros") and a[k] != b.get(k)]
sys.exit(f"two runs through ROS differ in {diff}" if diff else 0)
' "$out/ros.json" "$out/ros_again.json" || fail "the run through ROS is not reproducible"
/usr/bin/python3 - "$out/sim.json" "$out/ros.json" <<'PY'
import json, sys
sim, ros = (json.load(open(p)) for p in sys.argv[1:3])
keys = ["sim_seconds", "deliveries_requested", "deliveries_completed", "wrong_location",
        "collisions", "position_rmse_m", "distance_m"]
for k in keys:
    print(f"  {k:22} in-process {sim[k]!s:>20}   through ROS {ros[k]!s:>20}")
assert ros["sim_seconds"] == 600 and ros["ros"]["simulator_report"], ros["ros"]
# Every cycle's estimate is scored against that cycle's truth, the first one's included.
if ros.get("position_samples") != sim.get("position_samples"):
    sys.exit(f"estimates scored: {ros.get('position_samples')} through ROS, "
             f"{sim.get('position_samples')} in-process")
if ros["collisions"] != 0 or ros["deliveries_completed"] < 1:
    sys.exit(f"through ROS: {ros['collisions']} collisions, {ros['deliveries_completed']} deliveries")
PY
