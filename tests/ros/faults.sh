#!/usr/bin/env bash
# The ROS backend's reactions to a robot that fails (docs/ros.md, "Faults"): each is a clear
# error or a documented reaction, the robot is stopped, and the weights, the report and the
# trace are still written. Then a run with the topics renamed by remapping.
#   faults.sh FAULT_ROBOT LEARNER OUT_DIR
source "$(dirname "$0")/ros_test_lib.sh"
robot=$1 learner=$2 out=$3
rm -rf "$out" && mkdir -p "$out"

# run NAME EXPECTED_STATUS PROGRAM ARGS...: runs with a 60 s bound, output in NAME.log.
run() {
  local name=$1 expect=$2 status=0
  shift 2
  timeout 60 "$@" --weights "$out/$name.weights.json" --report "$out/$name.report.json" \
    --trace "$out/$name.trace" >"$out/$name.log" 2>&1 || status=$?
  [[ $status == "$expect" ]] || fail "$name: exit status $status, expected $expect: $(cat "$out/$name.log")"
}
expect_log() { grep -q -- "$2" "$out/$1.log" || fail "$1: the message lacks '$2': $(cat "$out/$1.log")"; }
expect_written() {
  local f
  for f in "$@"; do [[ -s "$out/$f" ]] || fail "$f was not written"; done
}

# 1. No master: refused at once with the master's address.
port=$(ros_free_port)
start=$SECONDS
ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$out/ros_home \
  run no_master 1 "$learner" --train --robot ros --ros-arg _timeout:=1
expect_log no_master "no ROS master at http://127.0.0.1:$port"
(( SECONDS - start < 20 )) || fail "no_master took $((SECONDS - start)) s"
expect_written no_master.weights.json no_master.report.json
# No cycle ran: the trace is there, with no line.
[[ -f $out/no_master.trace && ! -s $out/no_master.trace ]] || fail "the no-master run's trace was not written (empty)"
expect_log no_master "or point ROS_MASTER_URI at the robot's master"
echo "no master: refused after $((SECONDS - start)) s: $(grep -o 'error: .*' "$out/no_master.log" | cut -c1-100)"

ros_start_master "$out"

# 2. A topic that never publishes: the wait for the first scan gives up, naming the topic.
run silent 1 "$learner" --train --robot ros --ros-arg _startup_timeout:=2
expect_log silent "no sonar scan within 2 s: nothing arrived on /sonar"
expect_written silent.weights.json silent.report.json
[[ -f $out/silent.trace ]] || fail "the silent run's trace was not written"
echo "silent topic: $(grep -o 'error: .*' "$out/silent.log" | cut -c1-110)"

# The fault robot answers each command with one cycle; from cycle 4 on it misbehaves.
with_robot() { # NAME FAULT EXPECTED_STATUS PROGRAM_ARGS...
  local name=$1 fault=$2 expect=$3
  shift 3
  ros_bg "$out/$name.robot.log" "$robot" "__name:=robot_$name" "_fault:=$fault" _fault_cycle:=4
  local pid=$ros_last_pid
  ros_wait_topic /sonar
  run "$name" "$expect" "$learner" --robot ros "$@"
  ros_stop "$pid"
}

# 3. A scan of 23 ranges: an error naming the topic and the count; the robot stopped.
with_robot short_scan sonar_size 1 --train --ros-arg _timeout:=3
expect_log short_scan "the sonar scan on /sonar has 23 ranges; the ring has 24"
grep -q "the last 0 m/s 0 rad/s" "$out/short_scan.robot.log" || fail "short_scan: the robot was not stopped: $(cat "$out/short_scan.robot.log")"
expect_written short_scan.weights.json short_scan.report.json short_scan.trace
[[ $(wc -l <"$out/short_scan.trace") == 4 ]] || fail "short_scan: the trace has $(wc -l <"$out/short_scan.trace") cycles, not 4"
echo "short scan: $(grep -o 'error: .*' "$out/short_scan.log" | cut -c1-110)"

# 4. Odometry that jumps 5 m: the jump is not motion; the run goes on.
with_robot odom_jump odom_jump 0 --train --time 10
/usr/bin/python3 - "$out/odom_jump.report.json" "$out/odom_jump.trace" <<'PY' || fail "odom_jump: see above"
import json, sys
report = json.load(open(sys.argv[1]))
lines = [json.loads(l) for l in open(sys.argv[2])]
assert report["ros"]["odometry_jumps"] == 1, report["ros"]
assert report["sim_seconds"] == 10 and len(lines) == 21, (report["sim_seconds"], len(lines))
steps = [l["odom"][1] for l in lines]
# 10 cm/s commanded: 5 cm a cycle; the 500 cm jump is in no reading
assert max(steps) <= 5.0 + 1e-9 and abs(sum(steps) - 5.0 * 19) < 1e-6, steps
print(f"odometry jump: dropped (1 jump counted), the readings {min(steps[1:])}-{max(steps)} cm a cycle")
PY
grep -q "jumped 5.0[0-9]* m" "$out/odom_jump.log" || fail "odom_jump: no warning: $(cat "$out/odom_jump.log")"

# 5. A camera that hangs: after 1 s of waiting the robot is stopped, after 3 s an error.
with_robot stale_image stale_image 1 --train --ros-arg _timeout:=3 --ros-arg _stop_after:=1
expect_log stale_image "no camera image within 3 s: the newest image is stamped [0-9.]* s before the newest scan"
grep -q "the last 0 m/s 0 rad/s" "$out/stale_image.robot.log" || fail "stale_image: the robot was not stopped"
expect_written stale_image.weights.json stale_image.report.json stale_image.trace
/usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['ros']['stops_while_waiting']==1, r['ros']" \
  "$out/stale_image.report.json" || fail "stale_image: the stop is not in the report"
echo "stale image: $(grep -o 'error: .*' "$out/stale_image.log" | cut -c1-120)"

# 6. Topics renamed by remapping, on both sides: the run is the same as with the default names.
ros_bg "$out/remap.robot.log" "$robot" __name:=robot_remap _fault:=none sonar:=/b21/sonar_ring \
  odom:=/b21/odom cmd_vel:=/b21/cmd_vel
remap_pid=$ros_last_pid
ros_wait_topic /b21/sonar_ring
run remapped 0 "$learner" --robot ros --train --time 5 --ros-arg sonar:=/b21/sonar_ring \
  --ros-arg odom:=/b21/odom --ros-arg cmd_vel:=/b21/cmd_vel
ros_stop "$remap_pid"
/usr/bin/python3 -c "
import json, sys
r = json.load(open(sys.argv[1]))
assert r['ros']['scans_read'] == 11 and r['sim_seconds'] == 5, r
print('remapped topics: /b21/sonar_ring, /b21/odom, /b21/cmd_vel:', r['ros']['scans_read'], 'scans read')
" "$out/remapped.report.json" || fail "remapped topics"
