#!/usr/bin/env bash
# Recording and training from a bag, the workflow of docs/ros.md ("Recording and training from a
# bag") on a short bag: a guided data-collection run of ces_sim_node (the mail robot's demo
# route) is recorded with rosbag's recorder; the mail robot's nets are trained from the bag
# alone (ces-bag-train: mail --train --robot ros under rosbag play --clock, then mail_sensors on
# that run's trace); the robot then runs in-process and through ces_sim_node, the node started as
# the docs' test step starts it, on the same master as the recording's (the private parameters
# the recording left there are not used). The nets change, every scan of the bag is read once,
# the test run through ROS gives the in-process report key for key, and a file that is no bag
# is refused with its name. The commands are docs/ros.md's, with shorter times.
#   bag.sh SIM_NODE MAIL MAIL_SENSORS CES_BAG_TRAIN OUT_DIR [SECONDS]
source "$(dirname "$0")/ros_test_lib.sh"
node=$1 mail=$2 sensors=$3 bag_train=$4 out=$5 seconds=${6:-120}
rm -rf "$out" && mkdir -p "$out"
ros_start_master "$out"
topics=(/sonar /odom /image /base_pose_ground_truth /gesture_label /button)
scans_expected=$((seconds * 2 + 1))

# 1. Record the guided run, the simulator free-running at 10 times real time once the recorder
# is connected. rosbag's recorder is run directly (the `rosbag record` command runs it; Debian
# 12's Python wrapper cannot pass a SIGINT on from a script).
ros_bg "$out/node.log" "$node" _guide:=on _lockstep:=false _rate:=10 "_time:=$seconds" _seed:=101 \
  _guide_weave:=1.5 _guide_turn_every:=5 _min_subscribers:=1 _start_delay:=2
node_pid=$ros_last_pid
ros_wait_topic /sonar
record=/usr/lib/rosbag/record # Debian's python3-rosbag
[[ -x $record ]] || fail "rosbag's recorder $record is not installed (python3-rosbag)"
ros_bg "$out/record.log" "$record" -O "$out/run.bag" "${topics[@]}" __name:=recorder
record_pid=$ros_last_pid
for _ in $(seq 1 $((seconds * 3 + 100))); do ros_mine "$node_pid" || break; sleep 0.1; done
ros_mine "$node_pid" && fail "the simulator did not end its $seconds s: $(cat "$out/node.log")"
grep -q "ces_sim_node: $seconds simulated seconds (~time) done; exiting" "$out/node.log" ||
  fail "the node did not say that its ~time ended: $(cat "$out/node.log")"
sleep 1
ros_stop "$record_pid"
[[ -s $out/run.bag ]] || fail "rosbag record wrote no bag: $(cat "$out/record.log")"
scans=$(rosbag info --yaml "$out/run.bag" | /usr/bin/python3 -c '
import sys, yaml
info = yaml.safe_load(sys.stdin)
print(next(t["messages"] for t in info["topics"] if t["topic"] == "/sonar"))')
[[ $scans == "$scans_expected" ]] || fail "the bag has $scans scans, not $scans_expected"
echo "recorded: $out/run.bag, $scans scans, $(du -k "$out/run.bag" | cut -f1) KiB"

# 2. The nets as they are before training (two seconds in-process), then the bag alone: the
# mail robot's training run (its gesture nets, and the trace of labelled scans), then its
# sensor nets on that trace.
"$mail" --train --time 1 --seed 101 --weights "$out/start.json" >/dev/null 2>&1
cp "$out/start.json" "$out/weights.json"
start=$SECONDS
timeout 200 "$bag_train" --rate 10 "$out/run.bag" -- "$mail" --seed 101 --weights "$out/weights.json" \
  --report "$out/train.json" --trace "$out/train.trace" >"$out/train.log" 2>&1 ||
  fail "ces-bag-train exited with $?: $(tail -5 "$out/train.log")"
cp "$out/weights.json" "$out/after_bag.json"
timeout 200 "$sensors" --train --seed 101 --weights "$out/weights.json" -- "$out/train.trace" 2 \
  >"$out/sensors.log" 2>&1 || fail "mail_sensors on the bag's trace exited with $?: $(cat "$out/sensors.log")"
echo "trained from the bag in $((SECONDS - start)) s: $(tail -1 "$out/sensors.log" | cut -c1-120)"
/usr/bin/python3 - "$out/start.json" "$out/after_bag.json" "$out/weights.json" "$out/train.json" \
  "$scans_expected" "$seconds" <<'PY' || fail "training from the bag"
import json, sys
start, after_bag, final, report = (json.load(open(p)) for p in sys.argv[1:5])
scans, seconds = int(sys.argv[5]), float(sys.argv[6])
nets = lambda w: {a["name"]: a for a in w["approximators"] if not a["name"].endswith(":inputs")}
s, b, f = nets(start), nets(after_bag), nets(final)
by_bag = sorted(k for k in s if s[k] != b.get(k))
by_sensors = sorted(k for k in b if b[k] != f.get(k))
# every scan of the bag, each once, in order
assert report["training"] and report["ros"]["every_scan"] and report["ros"]["ended_by_timeout"], report
assert report["ros"]["scans_read"] == scans and report["sim_seconds"] == seconds, report
assert {"netLeft", "netRight"} <= set(by_bag), f"changed by the bag run: {by_bag}"
assert {"netSonar", "netX", "netY"} <= set(by_sensors), f"changed by mail_sensors: {by_sensors}"
print(f"nets changed by the bag run: {', '.join(by_bag)}; by mail_sensors on its trace: "
      f"{', '.join(by_sensors)}; {report['ros']['scans_read']} scans read")
PY

# 3. The trained robot runs in-process and through ces_sim_node, started as the docs' test step
# does, with only its seed: the recording's private parameters are still on the master (rosrun
# leaves them), and the node deletes them, saying so.
test_seconds=300
timeout 60 "$mail" --time $test_seconds --seed 202 --weights "$out/weights.json" \
  --report "$out/test.json" >/dev/null || fail "the in-process test run exited with $?"
[[ $(rosparam get /ces_sim_node/guide 2>/dev/null) == *on* ]] ||
  fail "the recording's ~guide is not on the master: the test would not test the reset"
ros_bg "$out/node2.log" "$node" _seed:=202
node_pid=$ros_last_pid
ros_wait_topic /sim_report
timeout 60 "$mail" --robot ros --time $test_seconds --seed 202 --weights "$out/weights.json" \
  --report "$out/test_ros.json" >/dev/null || fail "the test run through ROS exited with $?"
ros_stop "$node_pid"
grep -q "deleted the private parameters left on the master by an earlier run and not set on this command line: .*guide" \
  "$out/node2.log" || fail "the node did not say it deleted the leftovers: $(cat "$out/node2.log")"
/usr/bin/python3 - "$out/test.json" "$out/test_ros.json" "$test_seconds" <<'PY' || fail "the test runs differ"
import json, sys
sim, ros = (json.load(open(p)) for p in sys.argv[1:3])
wall = {"wall_seconds", "real_time_factor", "peak_rss_mib_by_hour", "heap_in_use_mib_by_hour"}
diff = [k for k in sorted(set(sim) | set(ros)) if k not in wall | {"robot", "ros"}
        and sim.get(k) != ros.get(k)]
for k in diff:
    print(f"  {k}: in-process {sim.get(k)!r}, through ROS {ros.get(k)!r}")
assert sim["sim_seconds"] == float(sys.argv[3]) and sim["guide"] == "off", sim
print(f"test runs of {sim['sim_seconds']} s: in-process and through ROS {sim['collisions']} "
      f"collisions, {sim['deliveries_completed']} of {sim['deliveries_requested']} delivered, "
      f"{sim['distance_m']:.2f} m" + ("" if diff else ": every key equal"))
sys.exit(1 if diff else 0)
PY

# 4. A bad bag is refused with its name.
echo "not a bag" >"$out/broken.bag"
status=0
timeout 60 "$bag_train" "$out/broken.bag" -- "$mail" --weights "$out/weights.json" \
  >"$out/broken.log" 2>&1 || status=$?
[[ $status == 2 ]] || fail "a broken bag: exit status $status: $(cat "$out/broken.log")"
grep -q "error: '$out/broken.bag' is not a readable ROS bag" "$out/broken.log" ||
  fail "a broken bag: $(cat "$out/broken.log")"
echo "refused: $(head -c 150 "$out/broken.log")"
