#!/usr/bin/env bash
# The mail robot trained in-process delivers through ROS: its weights come from the training
# stages of scripts/mail-demo.sh (1: the guided data run, mail --train, with the demo's route;
# 2: mail_sensors on that run's labelled trace), then it runs 600 simulated seconds with
# --robot ros against ces_sim_node (lock-stepped) and in-process, with two other seeds: the
# reports through ROS and in-process are equal key for key (but the wall-clock ones), gestures
# scored, no collision, deliveries made.
#   mail.sh SIM_NODE MAIL MAIL_SENSORS OUT_DIR
# CES_ROS_MAIL_TRAIN: seconds of the guided data run (default 7200, the demo's);
# CES_ROS_MAIL_WEIGHTS: a weights file to use instead of training.
source "$(dirname "$0")/ros_test_lib.sh"
node=$1 mail=$2 sensors=$3 out=$4
train=${CES_ROS_MAIL_TRAIN:-7200}
rm -rf "$out" && mkdir -p "$out"
start=$SECONDS
if [[ -n ${CES_ROS_MAIL_WEIGHTS:-} ]]; then
  cp "$CES_ROS_MAIL_WEIGHTS" "$out/weights.json" # the comparison again, with weights at hand
else
  # The guided run takes ~140 s of one core alone; the guard is for a hang, not a speed bar (a
  # machine shared with other builds has needed over 400 s).
  CES_GUIDE_WEAVE=1.5 CES_GUIDE_TURN_EVERY=5 timeout 800 "$mail" --train --time "$train" --seed 101 \
    --weights "$out/weights.json" --trace "$out/train.trace" --report "$out/train.json" ||
    fail "the guided data run exited with $?"
  timeout 300 "$sensors" --train --seed 101 --weights "$out/weights.json" -- "$out/train.trace" 5 ||
    fail "mail_sensors exited with $?"
  rm -f "$out/train.trace"
  echo "trained in-process in $((SECONDS - start)) s ($train s guided run, then mail_sensors)"
fi

ros_start_master "$out"
# Seed 4242's run ends while the robot waits for the button.
for seed in 202 4242; do
  timeout 120 "$mail" --time 600 --seed $seed --weights "$out/weights.json" \
    --report "$out/sim_$seed.json" || fail "the in-process run exited with $?"
  ros_bg "$out/node_$seed.log" "$node" _seed:=$seed
  node_pid=$ros_last_pid
  ros_wait_topic /sonar
  start=$SECONDS
  timeout 300 "$mail" --robot ros --time 600 --seed $seed --weights "$out/weights.json" \
    --report "$out/ros_$seed.json" || fail "mail --robot ros exited with $?"
  echo "seed $seed: 600 simulated seconds through ROS in $((SECONDS - start)) s"
  ros_stop "$node_pid"
done
# Lock-stepped, the run through ROS is the run in one process: every key of the reports equal
# but the wall-clock ones, the gestures scored.
for seed in 202 4242; do
  /usr/bin/python3 - "$out/sim_$seed.json" "$out/ros_$seed.json" <<'PY' || fail "seed $seed: the run through ROS is not the run in one process"
import json, sys
sim, ros = (json.load(open(p)) for p in sys.argv[1:3])
wall = {"wall_seconds", "real_time_factor", "peak_rss_mib_by_hour", "heap_in_use_mib_by_hour"}
for k in ["sim_seconds", "deliveries_requested", "deliveries_completed", "wrong_location",
          "collisions", "position_rmse_m", "position_error_max_m", "delivery_error_max_m",
          "gesture_test_examples", "gesture_error_rate", "distance_m"]:
    print(f"  {k:22} in-process {sim.get(k)!s:>20}   through ROS {ros.get(k)!s:>20}")
assert ros["robot"] == "ros" and ros["ros"]["simulator_report"], ros.get("ros")
diff = [k for k in sorted(set(sim) | set(ros)) if k not in wall | {"robot", "ros"}
        and sim.get(k) != ros.get(k)]
for k in diff:
    print(f"  differs: {k}: in-process {sim.get(k)!r}, through ROS {ros.get(k)!r}")
if diff:
    sys.exit(1)
assert sim["sim_seconds"] == 600, sim["sim_seconds"]
if not (sim["gesture_test_examples"] > 0 and sim["gesture_error_rate"] is not None):
    sys.exit(f"no gesture scored: {sim['gesture_test_examples']} examples")
if sim["collisions"] != 0 or sim["deliveries_completed"] < 1:
    sys.exit(f"{sim['collisions']} collisions, {sim['deliveries_completed']} deliveries")
print(f"  every key equal; {sim['horns']} honks, {sim['scans']} scans, "
      f"{ros['ros']['scans_read']} read by the program")
PY
done
