// The §6 programs: only the robot interface's capital names and plain C++.
#include "programs.hpp"

#include <ces/robot.hpp>

#include "table1_teacher.hpp"

#include <algorithm>
#include <cmath>

namespace sim_programs {

log& last_log() {
  static log l;
  return l;
}

namespace {
void note_scan(const double (&scan)[24]) {
  log& l = last_log();
  ++l.scans;
  int near_wall = 0;
  for (double r : scan) {
    ++l.readings;
    l.min_reading = std::min(l.min_reading, r);
    l.max_reading = std::max(l.max_reading, r);
    near_wall += r >= 80 && r <= 110;
  }
  if (near_wall >= 2) ++l.scans_with_near_wall;
}

// The robot at one fixed velocity, reading every sensor the log counts.
int drive_at(double trans, double rot) {
  last_log() = {};
  double scan[24];
  struct {
    double rotation, transl;
  } odometryData;
  SETVEL(trans, rot);
  for (;;) {
    GETSONAR(scan);
    note_scan(scan);
    GETODOM(&odometryData);
    last_log().transl_total += odometryData.transl;
    last_log().rotation_total += odometryData.rotation;
  }
}
} // namespace

int drive_straight_main() {
  return drive_at(MAXTRANSVEL, 0);
}

int spin_main() {
  return drive_at(0, MAXROTVEL);
}

int oracle_mail_main() {
  bind_table1_targets();
  last_log() = {};
  double scan[24], image[300];
  struct {
    double rotation, transl;
  } odometryData;
  struct {
    double x, y, dir;
  } stack[3];
  double xTarget, yTarget, thetaTarget;
  int targetLeft, targetRight;
  int numGoals = 0, activeGoal = 0;
  for (;;) {
    GETSONAR(scan);
    note_scan(scan);
    GETODOM(&odometryData);
    GETIMAGE(image);
    GETTARGET(&xTarget);
    GETTARGET(&yTarget);
    GETTARGET(&thetaTarget);
    GETTARGET(&targetLeft);
    GETTARGET(&targetRight);
    if (numGoals == 0) {
      if (targetLeft) stack[numGoals++] = {XA, YA, 1.0};
      if (targetRight) stack[numGoals++] = {XB, YB, 1.0};
      if (numGoals > 0) {
        stack[numGoals++] = {XHOME, YHOME, -1.0};
        activeGoal = 0;
      }
    } else if (stack[activeGoal].dir * (yTarget - stack[activeGoal].y) > 0.0) {
      SETVEL(0, 0);
      activeGoal = (activeGoal + 1) % numGoals;
      if (activeGoal)
        for (HORN(); !GETBUTTON();)
          ;
      else
        numGoals = 0;
    } else {
      const double goal = std::atan2(stack[activeGoal].y - yTarget, stack[activeGoal].x - xTarget);
      double diff = std::remainder(goal - thetaTarget, 2 * M_PI);
      double rot = std::clamp(2.0 * diff, -MAXROTVEL, MAXROTVEL);
      double trans = std::fabs(diff) < 0.5 ? MAXTRANSVEL : 0.0;
      if (scan[0] < 15.0 || scan[23] < 15.0 || scan[1] < 15.0) trans = 0.0;
      SETVEL(trans, rot);
    }
  }
}

} // namespace sim_programs
