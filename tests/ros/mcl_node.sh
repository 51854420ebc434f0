#!/usr/bin/env bash
# ces_mcl_node against the offline ces-mcl on a real log (docs/localization.md, "On a ROS robot"):
# the log becomes a bag (ces-log2bag, the odometry of ces-mcl's plan for the seed), the bag is
# played with `rosbag play --clock`, the node (ces-mcl --robot ros with the offline run's map,
# particle count, noise and start, every scan used) localizes, and its amcl_pose messages,
# recorded with rosbag's recorder, are the offline run's estimates: one per scan, equal to the
# trajectory file's 6 decimals.
# With AMCL_DEFAULTS=1 the node runs with amcl's defaults instead (only the map and the start
# given) and is scored against the log's reference poses.
#   [AMCL_DEFAULTS=1] mcl_node.sh CES_MCL CES_LOG2BAG LOG OUT_DIR [SCANS] [SEED] [RATE]
source "$(dirname "$0")/ros_test_lib.sh"
mcl=$1 log2bag=$2 log=$3 out=$4 scans=${5:-150} seed=${6:-11} rate=${7:-10}
particles=500
rm -rf "$out" && mkdir -p "$out"

# 1. Offline: the trajectory to match, and the map it used (for the node's map_file).
"$mcl" --log "$log" --mode tracking --seed "$seed" --particles "$particles" \
  --save-map "$out/map.yaml" --out "$out/offline" >"$out/offline.log" 2>&1 ||
  fail "offline ces-mcl: $(cat "$out/offline.log")"
offline_steps=$(($(wc -l <"$out/offline/trajectory.csv") - 1))
(( offline_steps >= scans )) || fail "the offline run has $offline_steps steps, fewer than $scans"

# 2. The bag: the first SCANS scans, with the plan's odometry for the seed.
"$log2bag" --scans "$scans" --seed "$seed" "$log" "$out/log.bag" >"$out/log2bag.log" 2>&1 ||
  fail "ces-log2bag: $(cat "$out/log2bag.log")"
read -r -a start < <("$log2bag" --scans 1 --seed "$seed" --print-initial-pose "$log" "$out/first.bag")
(( ${#start[@]} == 3 )) || fail "ces-log2bag --print-initial-pose gave '${start[*]}'"

# 3. The node on its own master, in the bag's time.
ros_start_master "$out"
rosparam set /use_sim_time true
if [[ ${AMCL_DEFAULTS:-0} == 1 ]]; then # amcl's defaults: only the map and the start
  ros_bg "$out/node.log" "$mcl" --robot ros --seed "$seed" "_map_file:=$out/map.yaml" \
    "${start[@]/#/_}"
else
  ros_bg "$out/node.log" "$mcl" --robot ros --seed "$seed" "_map_file:=$out/map.yaml" \
    "_max_particles:=$particles" _min_particles:=1 \
    _odom_alpha1:=0.02 _odom_alpha2:=0.01 _odom_alpha3:=0.02 _odom_alpha4:=0.01 \
    _laser_max_beams:=60 _laser_z_hit:=0.9 _laser_z_rand:=0.1 _laser_sigma_hit:=0.2 \
    _laser_likelihood_max_dist:=2.0 _update_min_d:=0 _update_min_a:=0 \
    "${start[@]/#/_}" _initial_cov_xx:=0 _initial_cov_yy:=0 _initial_cov_aa:=0
fi
node_pid=$ros_last_pid
ros_wait_topic /amcl_pose 30 || fail "the node did not advertise amcl_pose: $(cat "$out/node.log")"
ros_bg "$out/record.log" /usr/lib/rosbag/record -O "$out/poses.bag" /amcl_pose /particlecloud \
  __name:=recorder
record_pid=$ros_last_pid
# A counter beside the recorder: the test ends the recording once every scan's pose is out, not
# after a fixed sleep (a loaded machine filters the last scans later).
# (rospy.AnyMsg: the count needs no message classes, which Debian's rostopic lacks.)
ros_bg "$out/count.csv" /usr/bin/python3 -u -c '
import rospy
rospy.init_node("counter", disable_signals=False)
rospy.Subscriber("/amcl_pose", rospy.AnyMsg, lambda m: print(1, flush=True), queue_size=1000)
rospy.spin()'

sleep 2 # the recorder and the counter subscribe
# --wait-for-subscribers: no scan is published before the node (and the recorder) listen.
timeout 300 rosbag play --clock -r "$rate" -d 1 --wait-for-subscribers "$out/log.bag" \
  >"$out/play.log" 2>&1 || fail "rosbag play: $(tail -c 300 "$out/play.log")"
# Every scan gives a pose, except with amcl's defaults, whose update thresholds skip scans: then
# the count must stand still for 3 s. At most 60 s either way.
expected=$scans last=-1 still=0
[[ ${AMCL_DEFAULTS:-0} == 1 ]] && expected=$((scans + 1))
for _ in $(seq 1 600); do
  n=$(grep -c '^[0-9]' "$out/count.csv" || true)
  (( n >= expected )) && break
  if (( n == last )); then still=$((still + 1)); else still=0 last=$n; fi
  (( still >= 30 && expected > scans )) && break
  sleep 0.1
done
sleep 1 # the recorder writes what the counter has seen
ros_stop "$record_pid"
ros_mine "$node_pid" || fail "the node ended early: $(cat "$out/node.log")"
ros_stop "$node_pid"

# 4a. With amcl's defaults: the node's poses against the log's reference (the bag's
# map -> reference at each pose's stamp), the tracking bar of ces-mcl (RMSE <= 0.15 m, < 1 m off).
if [[ ${AMCL_DEFAULTS:-0} == 1 ]]; then
  /usr/bin/python3 - "$out/log.bag" "$out/poses.bag" <<'PY' || fail "ces_mcl_node with amcl's defaults"
import math, sys
import rosbag
ref = {}
with rosbag.Bag(sys.argv[1]) as b:
    for _, m, _ in b.read_messages(topics=["/tf"]):
        for t in m.transforms:
            if t.child_frame_id == "reference":
                ref[t.header.stamp.to_nsec()] = (t.transform.translation.x, t.transform.translation.y)
sq, n, worst = 0.0, 0, 0.0
with rosbag.Bag(sys.argv[2]) as b:
    for _, m, _ in b.read_messages(topics=["/amcl_pose"]):
        r = ref[m.header.stamp.to_nsec()]
        e = math.hypot(m.pose.pose.position.x - r[0], m.pose.pose.position.y - r[1])
        sq, n, worst = sq + e * e, n + 1, max(worst, e)
rmse = math.sqrt(sq / n)
print(f"amcl's defaults: {n} poses for {len(ref)} scans, position RMSE {rmse:.3f} m against the "
      f"reference, largest error {worst:.2f} m")
assert rmse <= 0.15 and worst < 1.0, "off the tracking bar"
PY
  exit 0
fi

# 4. The node's estimates against the offline ones, scan by scan.
/usr/bin/python3 - "$out/poses.bag" "$out/offline/trajectory.csv" "$scans" "$particles" <<'PY' ||
import csv, math, sys
import rosbag
bag, traj, scans, particles = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
rows = list(csv.DictReader(open(traj)))[:scans]
poses, clouds, full = [], 0, 0
with rosbag.Bag(bag) as b:
    for topic, m, _ in b.read_messages():
        if topic == "/amcl_pose":
            q = m.pose.pose.orientation
            yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
            poses.append((m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y,
                          yaw, m.header.frame_id))
        elif topic == "/particlecloud":
            clouds += 1
            # A cloud holds the distinct poses: the known start is one until the first motion
            # spreads it, and a scan that singles out one particle leaves its copies as one.
            assert 1 <= len(m.poses) <= particles, f"a particle cloud of {len(m.poses)}"
            full += len(m.poses) == particles
print(f"{len(poses)} amcl_pose messages, {clouds} particle clouds ({full} with all {particles} "
      f"poses distinct); offline: {len(rows)} steps")
assert len(poses) == len(rows), f"{len(poses)} poses for {len(rows)} scans"
assert clouds == len(poses), f"{clouds} particle clouds for {len(poses)} poses"
# The bag carries what the log reader gives the offline run (ranges and angles in float32, the
# odometry's x and y exactly); only the heading comes back from tf's quaternion a unit in the
# last place off. Every pose agrees to the trajectory file's 6 decimals.
equal, worst, sq_node, sq_offline = 0, 0.0, 0.0, 0.0
for k, (p, r) in enumerate(zip(poses, rows)):
    assert p[4] == "map", f"pose {k} in frame {p[4]}"
    d = max(abs(p[1] - float(r["est_x"])), abs(p[2] - float(r["est_y"])),
            abs(math.remainder(p[3] - float(r["est_theta"]), 2 * math.pi)))
    worst = max(worst, d)
    equal += d <= 1e-6
    if d > 1e-6:
        print(f"scan {k}: the node's pose {p[1:4]} is {d:.3g} from the offline "
              f"{r['est_x']}, {r['est_y']}, {r['est_theta']}")
    sq_node += (p[1] - float(r["ref_x"])) ** 2 + (p[2] - float(r["ref_y"])) ** 2
    sq_offline += float(r["error_m"]) ** 2
rmse_node, rmse_offline = math.sqrt(sq_node / len(rows)), math.sqrt(sq_offline / len(rows))
print(f"the node's poses: {equal} of {len(rows)} equal to the offline run's to 1e-6, the largest "
      f"difference {worst:.2e}; position RMSE against the reference {rmse_node:.6f} m (offline "
      f"{rmse_offline:.6f} m)")
assert equal == len(rows), f"only {equal} of {len(rows)} poses equal to the offline run's"
assert abs(rmse_node - rmse_offline) <= 0.001, "the RMSE moved by more than 1 mm"
PY
  fail "the node's poses differ from the offline run's"
