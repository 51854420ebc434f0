#!/usr/bin/env bash
# Installs everything CES needs to build, test and run on Debian 12, from Debian's packages only.
# Run as root. Safe to run again: apt-get skips what is already installed.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(
  cmake ninja-build g++ git clang-format-14   # clang-format: the formatting gate (scripts/check-format.sh)
  clang-14 libclang-14-dev llvm-14-dev      # cesc: Clang 14 libtooling
  libclang-rt-14-dev                        # libFuzzer and sanitizer runtimes (fuzz, asan presets)
  libeigen3-dev libfmt-dev                  # runtime
  librandom123-dev libsleef-dev             # the random engine (Philox) and the vector math
  catch2 libbenchmark-dev                   # tests and benchmarks
  liborocos-bfl-dev                         # the particle-filter peer (bench/pf_peer.cpp, tests/peer)
  libcli11-dev nlohmann-json3-dev           # program flags, weight files, reports
  libmrpt-dev mrpt-apps                     # the MRPT localization peer (peers/mrpt, scripts/mcl-compare.sh)
  libyaml-cpp-dev zlib1g-dev libpng-dev     # localization: map YAML, gzip laser logs, PNG maps
  python3 python3-numpy python3-matplotlib gnuplot-nox  # numpy peer benchmark, figures
  python3-sklearn                           # the wall-following peers (scripts/wall-following.sh)
  nodejs chromium                           # ces-view (npm ci + esbuild at build time) and its browser test
  slurm-wlm munge                           # ces-sweep's Slurm backend and its one-node test (docs/sweeps.md)
  # the ROS backend, ces_sim_node and their tests (docs/ros.md): Debian's ROS 1
  ros-core ros-core-dev libroscpp-dev librosbag-dev libtf2-msgs-dev   # librosbag-dev, libtf2-msgs-dev: also ces-log2bag
  python3-rosbag python3-rostopic python3-rosparam python3-rosmaster    # rosbag, rostopic, rosmaster
  libstd-msgs-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libros-rosgraph-msgs-dev
  libtf2-ros-dev libtf2-geometry-msgs-dev libstd-srvs-dev                # ces_mcl_node (tf, amcl's service)
)
# npm: Debian's package, unless the installed Node.js brings its own (NodeSource's nodejs does, and
# conflicts with Debian's npm).
command -v npm >/dev/null 2>&1 || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
