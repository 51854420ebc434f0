#!/usr/bin/env bash
# Recording and training from a bag (docs/ros.md, "Training from a bag"): a guided run of
# ces_sim_node is recorded with rosbag record; ces-bag-train then trains a program on the bag
# alone (rosbag play --clock, --robot ros): its nets change. A file that is no bag is refused
# with its name.
#   bag.sh SIM_NODE LEARNER CES_BAG_TRAIN OUT_DIR
source "$(dirname "$0")/ros_test_lib.sh"
node=$1 learner=$2 bag_train=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
ros_start_master "$out"
topics=(/sonar /odom /image /base_pose_ground_truth /gesture_label /button)

# 1. Record 60 s of a guided run (the operator at home with the dispatcher's gestures), the
# simulator free-running at 10 times real time once the recorder has subscribed.
ros_bg "$out/node.log" "$node" _guide:=on _lockstep:=false _rate:=10 _time:=60 _seed:=11 \
  _min_subscribers:=1 _start_delay:=2
node_pid=$ros_last_pid
ros_wait_topic /sonar
# rosbag record's own recorder (the `rosbag record` command runs it; its Python wrapper cannot
# pass on a SIGINT in Debian 12's version, so the recorder is started and stopped directly).
record=/usr/lib/rosbag/record # Debian's python3-rosbag
[[ -x $record ]] || fail "rosbag's recorder $record is not installed (python3-rosbag)"
ros_bg "$out/record.log" "$record" -O "$out/run.bag" "${topics[@]}" __name:=recorder
record_pid=$ros_last_pid
for _ in $(seq 1 300); do kill -0 "$node_pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$node_pid" 2>/dev/null && fail "the simulator did not end its 60 s: $(cat "$out/node.log")"
sleep 1
ros_stop "$record_pid"
[[ -s $out/run.bag ]] || fail "rosbag record wrote no bag: $(cat "$out/record.log")"
scans=$(rosbag info --yaml "$out/run.bag" | /usr/bin/python3 -c '
import sys, yaml
info = yaml.safe_load(sys.stdin)
print(next(t["messages"] for t in info["topics"] if t["topic"] == "/sonar"))')
(( scans >= 100 )) || fail "the bag has $scans scans of the 121"
echo "recorded: $out/run.bag, $scans scans, $(du -k "$out/run.bag" | cut -f1) KiB"

# 2. Weights to start from (a second in-process), then training from the bag alone.
"$learner" --train --time 1 --weights "$out/start.json" >/dev/null
cp "$out/start.json" "$out/weights.json"
start=$SECONDS
timeout 120 "$bag_train" --rate 10 "$out/run.bag" -- "$learner" --weights "$out/weights.json" \
  --report "$out/report.json" >"$out/train.log" 2>&1 || fail "ces-bag-train exited with $?: $(cat "$out/train.log")"
echo "trained from the bag in $((SECONDS - start)) s"
/usr/bin/python3 - "$out/start.json" "$out/weights.json" "$out/report.json" <<'PY' || fail "training from the bag"
import json, sys
before, after, report = (json.load(open(p)) for p in sys.argv[1:4])
assert report["training"] and report["ros"]["ended_by_timeout"], report
# every scan of the bag, each once, in order (the bag's 60 s: 121 scans)
assert report["ros"]["scans_read"] == 121 and report["sim_seconds"] == 60, report
nets = lambda w: {a["name"]: a for a in w["approximators"]}
b, a = nets(before), nets(after)
changed = [k for k in b if not k.endswith(":inputs") and b[k] != a.get(k)]
assert "netX" in changed and "netLeft" in changed, f"changed: {changed}"
print(f"nets changed: {', '.join(sorted(changed))}; {report['ros']['scans_read']} scans read")
PY

# 3. A bad bag is refused with its name.
echo "not a bag" >"$out/broken.bag"
status=0
timeout 60 "$bag_train" "$out/broken.bag" -- "$learner" --weights "$out/weights.json" \
  >"$out/broken.log" 2>&1 || status=$?
[[ $status == 2 ]] || fail "a broken bag: exit status $status: $(cat "$out/broken.log")"
grep -q "error: '$out/broken.bag' is not a readable ROS bag" "$out/broken.log" ||
  fail "a broken bag: $(cat "$out/broken.log")"
echo "refused: $(head -c 150 "$out/broken.log")"
