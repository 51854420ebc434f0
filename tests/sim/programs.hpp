// Robot programs written only from spec §6 (the capital names), as plain C++.
#pragma once

namespace sim_programs {

// What the programs saw, for the tests to check.
struct log {
  long scans = 0;
  long readings = 0, below_min = 0, above_max = 0;
  double min_reading = 1e300, max_reading = -1e300;
  long scans_with_near_wall = 0; // scans with at least two readings between 80 and 110 cm
  double transl_total = 0, rotation_total = 0;
};
log& last_log();

// SETVEL(MAXTRANSVEL, 0) once, then reads its sensors for ever: it drives straight on until
// it hits something (the bumper stops it).
int drive_straight_main();
// SETVEL(0, MAXROTVEL) once, then reads its sensors for ever: it spins in place.
int spin_main();
// Table 1's scheduler with the teacher's ground truth in place of the learnt estimates:
// delivers mail by the gestures (GETTARGET(&targetLeft/&targetRight)), navigates on
// GETTARGET(&xTarget/&yTarget/&thetaTarget), stops when its front sonars read under 15 cm.
int oracle_mail_main();

} // namespace sim_programs
