#!/usr/bin/env bash
# cesc against `clang++ -fsyntax-only` on cesc's own output, in the same run.
#
#   bench/cesc_vs_syntax.sh [path/to/cesc] [runs] [program.ces]
#
# Translates a CES program once, then times RUNS translations and RUNS syntax-only parses of
# the translation, alternating, and prints the median of each and their ratio (the goal is at
# most 1.5). The program is the given .ces file (docs/performance.md uses examples/mail.ces), or
# by default a 150-line one written to a scratch directory (problocks, a probloop, lifted ifs,
# functions, loops; in the style of the paper's Table 1). Uses hyperfine when installed.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cesc="${1:-$here/build/compiler/cesc}"
runs="${2:-10}"
program="${3:-}"
cxx="${CXX_SYNTAX:-clang++-14}"
command -v "$cxx" >/dev/null || cxx=clang++
inc="$here/runtime/include"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

cat > "$work/bench.ces" <<'EOF'
// A 150-line CES program for timing cesc (bench/cesc_vs_syntax.sh).
#include <cmath>
#include <fmt/core.h>
#include <vector>

struct Odometry { double rotation, transl; };
struct Goal { double x, y, dir; };

static double wrap(double a) {
  while (a < 0) a += 2 * M_PI;
  while (a >= 2 * M_PI) a -= 2 * M_PI;
  return a;
}

static int sector(double theta) { return int(theta / M_PI * 12.0) % 24; }

static std::vector<double> fake_scan(int step) {
  std::vector<double> s(24);
  for (int i = 0; i < 24; ++i) s[i] = 100.0 + 10.0 * std::sin(0.3 * i + step);
  return s;
}

static Odometry fake_odometry(int step) { return Odometry{0.01 * (step % 7), 5.0 + step % 3}; }

int main() {
  prob<double> alpha = UNIFORM1D(0.0, M_PI);
  prob<double> theta = UNIFORM1D(0.0, M_PI);
  prob<double> x = 0.0, y = 0.0;
  prob<double> alphaLocal, thetaLocal, probRotation, probTransl;
  prob<double> transVel, rotVel;
  prob<int> coin = {{0, 0.5}, {1, 0.5}};
  prob<std::vector<double>> newSonar(2);
  std::vector<Goal> goals = {{100, 0, 1}, {200, 50, 1}, {0, 0, -1}};
  int activeGoal = 0;
  double t = 0, v = 0;

  for (int step = 0; step < 3; ++step) {
    std::vector<double> scan = fake_scan(step);
    alphaLocal = NORMAL1D(0.5 + 0.01 * step, 0.01);
    alpha = multiply(alpha, alphaLocal);
    probloop(alphaLocal, coin; thetaLocal){
      if (coin)
        thetaLocal = alphaLocal;
      else
        thetaLocal = alphaLocal + M_PI;
    }
    theta = multiply(theta, thetaLocal);
    probloop(theta, scan; newSonar){
      int i = sector(theta);
      int j = (i + 12) % 24;
      if (scan[i] < 300.0) newSonar[0] = scan[i];
      if (scan[j] < 300.0) newSonar[1] = scan[j];
    }
    Odometry odometryData = fake_odometry(step);
    probRotation = prob<double>(odometryData.rotation)
                 + NORMAL1D(0.0, 0.1 * std::fabs(odometryData.rotation));
    alpha += probRotation;
    if (alpha < 0.0) alpha += M_PI;
    if (alpha >= M_PI) alpha -= M_PI;
    theta += probRotation;
    if (theta < 0.0) theta += 2.0 * M_PI;
    if (theta >= 2.0 * M_PI) theta -= 2.0 * M_PI;
    theta = probtrunc(theta, 0.01);
    probTransl = (prob<double>) odometryData.transl
               + NORMAL1D(0.0, 0.1 * std::fabs(odometryData.transl));
    x = x + probTransl * cos(theta);
    y = y + probTransl * sin(theta);
    x.truncate(0.01);
    y.truncate(0.01);

    double xGoal = goals[activeGoal].x;
    double yGoal = goals[activeGoal].y;
    probloop(theta, x, y, xGoal, yGoal;
             transVel, rotVel){
      double thetaGoal = atan2(y - yGoal, x - xGoal);
      double thetaDiff = thetaGoal - theta;
      if (thetaDiff < -M_PI) thetaDiff += 2.0 * M_PI;
      if (thetaDiff > M_PI) thetaDiff -= 2.0 * M_PI;
      if (thetaDiff < 0.0)
        rotVel = 0.5;
      else
        rotVel = -0.5;
      if (std::fabs(thetaDiff) > 0.25 * M_PI)
        transVel = 0;
      else
        transVel = 30.0;
    }
    v = double(rotVel);
    t = double(transVel);
    if (scan[0] < 15.0 || scan[23] < 15.0) t = 0.0;
    if (goals[activeGoal].dir * (double(y) - goals[activeGoal].y) > 0.0)
      activeGoal = (activeGoal + 1) % int(goals.size());
    fmt::print("step {}: v={:.3f} t={:.3f} goal={}\n", step, v, t, activeGoal);
  }

  // A second part: a little state machine with lifted chains.
  prob<int> mode = {{0, 0.5}, {1, 0.3}, {2, 0.2}};
  prob<double> speed = UNIFORM1D(0.0, 10.0);
  prob<double> command;
  if (mode == 0) {
    command = 0.0;
  } else if (mode == 1 && speed > 5.0) {
    double half = speed / 2;
    command = half;
  } else {
    command = speed;
  }
  prob<double> heading = NORMAL1D(0.0, 1.0);
  if (heading < -M_PI) heading += 2 * M_PI;
  else if (heading > M_PI) heading -= 2 * M_PI;
  prob<double> total;
  problock (command, heading; total) {
    total = 0;
    for (int k = 0; k < 4; ++k) {
      total += command * std::cos(heading + k);
      if (total > 100) total = 100;
    }
  }
  prob<double> smooth;
  problock (total; smooth) {
    double acc = total;
    for (int k = 0; k < 3; ++k) acc = 0.5 * acc + 0.5 * wrap(acc);
    smooth = acc;
  }
  fmt::print("alpha {}\ntheta {}\n", alpha, theta);
  fmt::print("x {}\ny {}\n", x, y);
  fmt::print("command {}\n", command);
  fmt::print("total {}\nsmooth {}\n", total, smooth);
  fmt::print("P(command > 2) = {:.3f}\n", P(command > 2.0));
  fmt::print("mean(newSonar) = [{:.1f}, {:.1f}]\n", mean(newSonar)[0], mean(newSonar)[1]);
  double expectation = x;
  fmt::print("E[x] = {:.3f}\n", expectation);
  // type-I and type-II operations on the estimates
  prob<double> sum = x + y;
  prob<double> fused = multiply(NORMAL1D(expectation, 4.0), NORMAL1D(expectation + 1.0, 4.0));
  prob<int> dice = UNIFORMINT(1, 6);
  prob<int> two = dice + dice;
  prob<double> spread;
  problock (sum, fused; spread) {
    spread = std::fabs(sum - fused);
    if (spread > 1000) spread = 1000;
  }
  fmt::print("two dice {}\n", two);
  fmt::print("spread {:.3f} sum {:.3f}\n", mean(spread), mean(sum));
  fmt::print("P(two == 7) = {:.4f}\n", mass(two, 7));
  return 0;
}
EOF
[ -n "$program" ] && cp "$program" "$work/bench.ces"
lines=$(wc -l < "$work/bench.ces")
"$cesc" "$work/bench.ces" -o "$work/bench.cpp" --runtime-include "$inc"
syntax=("$cxx" -fsyntax-only -std=c++20 -I "$inc" "$work/bench.cpp")
"${syntax[@]}"
echo "program: $lines lines of CES; translation: $(wc -l < "$work/bench.cpp") lines of C++"

if command -v hyperfine >/dev/null; then
  hyperfine -N -w 1 -r "$runs" --export-json "$work/h.json" \
    "$cesc $work/bench.ces -o $work/out.cpp --runtime-include $inc" "${syntax[*]}"
  python3 - "$work/h.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["results"]
print(f"ratio cesc / clang++ -fsyntax-only (median): {r[0]['median'] / r[1]['median']:.2f}")
PY
  exit 0
fi

now() { date +%s.%N; }
a=(); b=()
for ((i = 0; i < runs; ++i)); do
  s=$(now); "$cesc" "$work/bench.ces" -o "$work/out.cpp" --runtime-include "$inc"; e=$(now); a+=("$(echo "$e - $s" | bc -l)")
  s=$(now); "${syntax[@]}"; e=$(now); b+=("$(echo "$e - $s" | bc -l)")
done
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }
ma=$(median "${a[@]}"); mb=$(median "${b[@]}")
printf 'cesc:                  median %.3f s over %d runs\n' "$ma" "$runs"
printf 'clang++ -fsyntax-only: median %.3f s over %d runs\n' "$mb" "$runs"
printf 'ratio cesc / clang++ -fsyntax-only: %.2f\n' "$(echo "$ma / $mb" | bc -l)"
