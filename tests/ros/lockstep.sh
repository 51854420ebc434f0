#!/usr/bin/env bash
# The spin and drive-straight programs through ROS give the reports they give in one process:
# rosmaster on a free loopback port, ces_sim_node (lock-stepped) and the program with
# --robot ros, against the same program and seed in-process. Every key of the report must be
# equal but the wall-clock ones (the run is lock-stepped: the same figures, not only close ones).
#   lockstep.sh SIM_NODE SPIN DRIVE_STRAIGHT OUT_DIR [SECONDS]
source "$(dirname "$0")/ros_test_lib.sh"
node=$1 spin=$2 drive=$3 out=$4 seconds=${5:-300}
rm -rf "$out" && mkdir -p "$out"
ros_start_master "$out"
compare() { # NAME PROGRAM SEED COLLISIONS(none|some)
  local name=$1 program=$2 seed=$3 expect=$4
  "$program" --time "$seconds" --seed "$seed" --report "$out/$name.sim.json" >/dev/null
  ros_bg "$out/$name.node.log" "$node" "_seed:=$seed" # as docs/ros.md starts it
  local node_pid=$ros_last_pid
  ros_wait_topic /sonar
  local start=$SECONDS
  timeout 120 "$program" --robot ros --time "$seconds" --seed "$seed" \
    --report "$out/$name.ros.json" --trace "$out/$name.ros.trace" >/dev/null ||
    fail "$name --robot ros exited with $?"
  echo "$name: $seconds simulated seconds through ROS in $((SECONDS - start)) s"
  ros_stop "$node_pid"
  /usr/bin/python3 - "$out/$name.sim.json" "$out/$name.ros.json" "$expect" "$seconds" <<'PY' || fail "$name: the reports differ"
import json, sys
sim, ros = (json.load(open(p)) for p in sys.argv[1:3])
expect, seconds = sys.argv[3], float(sys.argv[4])
wall = {"wall_seconds", "real_time_factor", "peak_rss_mib_by_hour", "heap_in_use_mib_by_hour"}
diff = [k for k in sorted(set(sim) | set(ros))
        if k not in wall | {"robot", "ros"} and sim.get(k) != ros.get(k)]
for k in diff:
    print(f"  {k}: in-process {sim.get(k)!r}, through ROS {ros.get(k)!r}")
assert ros["robot"] == "ros" and ros["ros"]["simulator_report"], ros.get("ros")
assert ros["sim_seconds"] == seconds, ros["sim_seconds"]
assert (ros["collisions"] == 0) == (expect == "none"), ros["collisions"]
print(f"  collisions {ros['collisions']}, sim_seconds {ros['sim_seconds']}, scans {ros['scans']}, "
      f"distance {ros['distance_m']:.2f} m: the same in both")
sys.exit(1 if diff else 0)
PY
  [[ $(wc -l <"$out/$name.ros.trace") == $(/usr/bin/python3 -c "print(int($seconds / 0.5) + 1)") ]] ||
    fail "$name: the trace has $(wc -l <"$out/$name.ros.trace") lines"
}
compare spin "$spin" 4 none
compare drive_straight "$drive" 4 some
