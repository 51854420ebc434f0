# Shared by the ROS tests (sourced): a ROS master of their own on a free loopback port, the
# processes they start, and their end. Every process started through ros_bg is ended when the
# test script exits (SIGINT, SIGTERM after 1 s, SIGKILL after 3 s more); every wait is bounded.
set -euo pipefail
ros_pids=()
# ros_mine PID: PID is still a running child of this shell. A process that has ended may have
# its number given to another program's process; only our own are ever signalled.
ros_mine() {
  local line
  line=$(ps -o ppid=,stat= -p "$1" 2>/dev/null) || return 1
  read -r ppid stat <<<"$line"
  [[ $ppid == "$$" && $stat != Z* ]]
}

# Background jobs of a script ignore SIGINT unless they handle it themselves (roscpp nodes do;
# rosmaster, a Python program, does not): SIGINT first, then SIGTERM, then SIGKILL.
ros_cleanup() {
  local p mine=()
  for p in "${ros_pids[@]}"; do ros_mine "$p" && mine+=("$p"); done
  ros_pids=("${mine[@]}")
  for p in "${ros_pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for _ in $(seq 1 10); do
    local alive=0
    for p in "${ros_pids[@]}"; do ros_mine "$p" && alive=1; done
    [[ $alive == 0 ]] && break
    sleep 0.1
  done
  for p in "${ros_pids[@]}"; do ros_mine "$p" && kill -TERM "$p" 2>/dev/null; done
  for _ in $(seq 1 30); do
    local alive=0
    for p in "${ros_pids[@]}"; do ros_mine "$p" && alive=1; done
    [[ $alive == 0 ]] && break
    sleep 0.1
  done
  for p in "${ros_pids[@]}"; do
    if ros_mine "$p"; then
      echo "ros test: $(ps -o args= -p "$p" | cut -c1-80) did not end on SIGINT or SIGTERM" >&2
      kill -KILL "$p" 2>/dev/null || true
    fi
  done
  ros_pids=()
}
trap ros_cleanup EXIT

# ros_bg LOG COMMAND...: starts COMMAND in the background, its output in LOG; sets ros_last_pid.
ros_bg() {
  local log=$1
  shift
  "$@" >"$log" 2>&1 &
  ros_last_pid=$!
  ros_pids+=("$ros_last_pid")
}

# ros_stop PID: ends one process started with ros_bg (SIGINT, SIGKILL after 5 s) and waits.
ros_stop() {
  local p rest=()
  if ros_mine "$1"; then
    kill -INT "$1" 2>/dev/null || true
    for _ in $(seq 1 50); do ros_mine "$1" || break; sleep 0.1; done
    if ros_mine "$1"; then
      echo "ros test: $(ps -o args= -p "$1" | cut -c1-80) did not end on SIGINT" >&2
      kill -KILL "$1" 2>/dev/null || true
    fi
  fi
  wait "$1" 2>/dev/null || true
  for p in "${ros_pids[@]}"; do [[ $p == "$1" ]] || rest+=("$p"); done
  ros_pids=("${rest[@]}")
}

ros_free_port() {
  /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# ros_start_master DIR: rosmaster --core on a free port of 127.0.0.1, logs under DIR.
ros_start_master() {
  local dir=$1 port
  port=$(ros_free_port)
  export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1
  export ROS_HOME=$dir/ros_home ROS_LOG_DIR=$dir/ros_log
  unset ROS_NAMESPACE
  mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
  ros_bg "$dir/rosmaster.log" rosmaster --core -p "$port"
  for _ in $(seq 1 100); do
    (exec 3<>/dev/tcp/127.0.0.1/"$port") 2>/dev/null && return 0
    sleep 0.1
  done
  echo "rosmaster did not start on port $port: $(cat "$dir/rosmaster.log")" >&2
  return 1
}

# ros_wait_topic TOPIC [SECONDS]: until TOPIC is advertised (default 15 s).
ros_wait_topic() {
  local limit=${2:-15} start=$SECONDS
  until rostopic list 2>/dev/null | grep -qx "$1"; do
    (( SECONDS - start < limit )) || { echo "no $1 after $limit s" >&2; return 1; }
    sleep 0.2
  done
}

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
