// Poses in the plane and the odometry motion model, for localization programs.
//
// pose2d is a plain value: prob<pose2d> is a weighted set of poses like any prob<T>. Its mean
// takes the heading's circular mean (the angle of the weighted mean of unit vectors), so a cloud
// straddling +-pi has its mean at pi rather than at 0; its covariance measures the heading's
// deviations from that mean, wrapped into (-pi, pi].
//
// sample_motion_model_odometry is the odometry motion model of Probabilistic Robotics (Thrun,
// Burgard and Fox, Table 5.6) as a library draw: the motion between two odometry poses is split
// into a rotation, a translation and a rotation, each perturbed by a normal whose variance is
// a1 rot^2 + a2 trans^2 (rotations) or a3 trans^2 + a4 (rot1^2 + rot2^2) (translation), drawn
// once per sample. The noise of a motion shorter than 1 cm has no first-rotation part (its
// direction is noise), and a backward motion (the direction opposite the heading) counts its
// rotations' noise from the nearer of the two directions, as amcl does, so reversing is not
// seen as a half turn; with all alphas 0 the motion is applied exactly.
#pragma once

#include <ces/prob.hpp>

#include <array>
#include <cmath>

namespace ces {

// A 2-D pose: metres and radians (theta counter-clockwise from the x axis).
struct pose2d {
  double x = 0.0, y = 0.0, theta = 0.0;
  friend bool operator==(const pose2d&, const pose2d&) = default;
};

// a wrapped into (-pi, pi].
double wrap_angle(double a);

// The weighted mean position and the circular mean heading.
pose2d mean(const prob<pose2d>& p);
// The 3 x 3 covariance of (x, y, theta) about mean(p), heading deviations wrapped.
std::array<std::array<double, 3>, 3> covariance(const prob<pose2d>& p);

// The motion from odometry pose `from` to odometry pose `to`, expressed as Probabilistic
// Robotics' (rot1, trans, rot2).
struct odometry_motion {
  double rot1 = 0.0, trans = 0.0, rot2 = 0.0;
};
// Exact: apply_motion(from, motion_between(from, to)) is `to` (to rounding).
odometry_motion motion_between(const pose2d& from, const pose2d& to);
// The standard deviations of the motion model's noise on rot1, trans and rot2 for the motion m
// (the header's model: |rot1| and |rot2| taken from the nearer of forward and backward, no
// first-rotation part for a motion shorter than 1 cm). The one place the model's noise is
// computed: the motion model's draws and the noisy odometry of a localization run's plan.
odometry_motion motion_noise_sd(const odometry_motion& m, const std::array<double, 4>& alpha);
// The pose reached from `p` by the motion.
pose2d apply_motion(const pose2d& p, const odometry_motion& m);

// Every pose of x moved by the odometry from `from` to `to`, with the motion model's noise
// (alpha = a1..a4, each >= 0; all 0: the motion applied exactly). A point mass becomes
// config().samples samples; a sampled x keeps its weights, one draw per sample.
prob<pose2d> sample_motion_model_odometry(const prob<pose2d>& x, const pose2d& from,
                                          const pose2d& to, const std::array<double, 4>& alpha);

// Uniform poses: positions drawn uniformly from the given cells (centre +- half a cell),
// headings uniform in (-pi, pi]. config().samples samples.
prob<pose2d> uniform_poses(const std::vector<pose2d>& cell_centres, double cell_size);

} // namespace ces
