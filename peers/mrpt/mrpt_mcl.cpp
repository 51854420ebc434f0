// ces_mrpt_mcl: MRPT 2.5's particle filter (mrpt::slam::CMonteCarloLocalization2D) run on the
// same plan, map and scoring as ces-mcl (examples/mcl.ces), so that the two filters are compared
// on equal inputs. Command line as ces-mcl: --log --map --mode --particles --odom-noise --seed
// --out; writes OUT/report.json (filter "mrpt"), OUT/trajectory.csv and OUT/mcl.png through
// ces::write_mcl_outputs. docs/localization.md ("The peer: MRPT 2.5") gives the configuration and
// why.
//
// Design:
// - Inputs: the log (read_carmen_log), the map (read_map, or map_from_log like ces-mcl) and the
//   plan (plan_mcl_run with the same log, mode, alphas and seed: the same noisy odometry bit for
//   bit). Outputs: one estimate per plan step into ces::mcl_scorer, then write_mcl_outputs.
// - The map: the occupancy_grid converted cell by cell into a COccupancyGridMap2D (occupied ->
//   free-probability 0, free -> 1, unknown -> 0.5). MRPT snaps a grid's limits to multiples of
//   its resolution, so the MRPT grid starts at (0, 0) and the whole run happens in a frame shifted
//   by -map.origin: every pose given to MRPT has the origin subtracted, every estimate gets it
//   back. A pure translation, so headings and odometry increments are unchanged.
// - The measurement model: MRPT's likelihood field (lmLikelihoodField_Thrun) set to the same
//   density as ces::likelihood_field: per beam z_hit N(d; 0, sigma) + z_rand / random_range, d
//   capped at max_distance, and the same beams: the scan handed to MRPT has exactly the beams
//   likelihood_field::select picks marked valid, and LF_decimation is 1.
// - The motion model: each step's odometry increment as a CActionRobotMovement2D with mmThrun
//   (MRPT's sample_motion_model_odometry); the alpha mapping is in thrun_options below.
// - Two MRPT 2.5.8 behaviours are worked around, each where it is met: the Thrun model's sample
//   pool has weights with which every particle would draw the same increment (make_action), and
//   the likelihood field's point cloud of a scan would keep 2 of the 60 chosen beams (run).
// - The filter: pfStandardProposal with multinomial resampling when the ESS falls below 0.5 (the
//   settings of MRPT's pf-localization example), a fixed particle count (no KLD), seeded through
//   MRPT's global random generator (the only one its filter draws from).
// - Timing: the filter's own work per step (the scan's conversion and beam choice, the action,
//   CParticleFilter::executeOn and the mean), not reading, map building or writing. The
//   likelihood field's per-cell cache, which MRPT fills lazily, is filled before the first step,
//   as ces::likelihood_field builds its table in its constructor.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/localization.hpp>
#include <ces/mcl_run.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <mrpt/bayes/CParticleFilter.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPosePDFParticles.h>
#include <mrpt/random/RandomGenerators.h>
#include <mrpt/slam/CMonteCarloLocalization2D.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace {

using mrpt::maps::COccupancyGridMap2D;
using mrpt::obs::CActionRobotMovement2D;

// The Thrun model's pool of motion samples per step, from which every particle draws its
// increment: MRPT's default nParticlesCount.
constexpr std::uint32_t thrun_pool_samples = 300;

struct run_options {
  std::string log, map, mode = "tracking", odom_noise, out = "out/mcl-mrpt";
  // The filter's motion model's alphas when they differ from the plan's (this harness only).
  std::string filter_noise;
  long long particles = 0; // 0: as ces-mcl, ces::default_particles(mode)
  std::uint64_t seed = 1;
};

// The run's frame: MRPT pose = CES pose - origin (see the design notes).
struct frame_shift {
  double x = 0.0, y = 0.0;
  mrpt::math::TPose2D to_mrpt(const ces::pose2d& p) const { return {p.x - x, p.y - y, p.theta}; }
  ces::pose2d to_ces(const mrpt::math::TPose2D& p) const {
    return {p.x + x, p.y + y, ces::wrap_angle(p.phi)};
  }
};

// The occupancy grid as MRPT's, with the likelihood options that make its likelihood field the
// same density as ces::likelihood_field with parameters lf.
COccupancyGridMap2D::Ptr make_mrpt_map(const ces::occupancy_grid& map,
                                       const ces::likelihood_field_params& lf) {
  auto grid = COccupancyGridMap2D::Create();
  const double res = map.resolution;
  grid->setSize(0.0f, static_cast<float>(static_cast<double>(map.width) * res), 0.0f,
                static_cast<float>(static_cast<double>(map.height) * res), static_cast<float>(res),
                0.5f);
  if (grid->getSizeX() != map.width || grid->getSizeY() != map.height)
    throw ces::error("the MRPT grid's size differs from the map's");
  // MRPT stores the probability of a cell being free; its likelihood field counts a cell as an
  // obstacle when that is below 0.5, so unknown cells (0.5) are free there as in CES.
  for (std::size_t iy = 0; iy < map.height; ++iy)
    for (std::size_t ix = 0; ix < map.width; ++ix)
      grid->setCell(static_cast<int>(ix), static_cast<int>(iy),
                    map.is_occupied(ix, iy) ? 0.0f
                    : map.is_free(ix, iy)   ? 1.0f
                                            : 0.5f);

  auto& o = grid->likelihoodOptions;
  o.likelihoodMethod = COccupancyGridMap2D::lmLikelihoodField_Thrun;
  o.LF_stdHit = static_cast<float>(lf.sigma_hit);
  // MRPT's beam likelihood is LF_zHit exp(-d^2 / (2 LF_stdHit^2)) + LF_zRandom / LF_maxRange: an
  // unnormalised normal. LF_zHit = z_hit / (sigma sqrt(2 pi)) makes it CES's density exactly.
  o.LF_zHit = static_cast<float>(lf.z_hit / (lf.sigma_hit * std::sqrt(2.0 * std::numbers::pi)));
  o.LF_zRandom = static_cast<float>(lf.z_rand);
  o.LF_maxRange = static_cast<float>(lf.random_range);
  o.LF_maxCorrsDistance = static_cast<float>(lf.max_distance);
  o.LF_decimation = 1;                 // the scan holds only the beams CES uses (to_mrpt_scan)
  o.LF_useSquareDist = false;          // exp(-d^2 / 2 sigma^2), Thrun's field
  o.LF_alternateAverageMethod = false; // the product of the beams' likelihoods
  o.enableLikelihoodCache = true;
  return grid;
}

// Fills MRPT's per-cell likelihood cache: one evaluation at every cell centre.
void fill_likelihood_cache(COccupancyGridMap2D& grid) {
  mrpt::maps::CSimplePointsMap centres;
  centres.reserve(grid.getSizeX() * grid.getSizeY());
  for (unsigned iy = 0; iy < grid.getSizeY(); ++iy)
    for (unsigned ix = 0; ix < grid.getSizeX(); ++ix)
      centres.insertPointFast(grid.idx2x(ix), grid.idx2y(iy), 0.0f);
  grid.computeLikelihoodField_Thrun(&centres, nullptr);
}

// MRPT's Thrun model with ces-mcl's alphas. Probabilistic Robotics (Table 5.6) and ces-mcl give
// each of rot1, trans, rot2 a normal of variance a1 rot^2 + a2 trans^2 (rotations) and
// a3 trans^2 + a4 (rot1^2 + rot2^2) (translation); MRPT gives it the standard deviation
// alfa1 |rot| + alfa2 trans and alfa3 trans + alfa4 (|rot1| + |rot2|). alfa_i = sqrt(a_i) makes
// them equal whenever one of the two terms is zero (a pure turn, a straight drive) and MRPT's at
// most sqrt(2) wider otherwise. Units: a1, a3 1; a2 rad^2/m^2; a4 m^2/rad^2; alfa1 rad/rad, alfa2
// rad/m, alfa3 m/m, alfa4 m/rad.
CActionRobotMovement2D::TMotionModelOptions thrun_options(const ces::odometry_alphas& a) {
  CActionRobotMovement2D::TMotionModelOptions m;
  m.modelSelection = CActionRobotMovement2D::mmThrun;
  m.thrunModel.nParticlesCount = thrun_pool_samples;
  m.thrunModel.alfa1_rot_rot = static_cast<float>(std::sqrt(a[0]));
  m.thrunModel.alfa2_rot_trans = static_cast<float>(std::sqrt(a[1]));
  m.thrunModel.alfa3_trans_trans = static_cast<float>(std::sqrt(a[2]));
  m.thrunModel.alfa4_trans_rot = static_cast<float>(std::sqrt(a[3]));
  m.thrunModel.additional_std_XY = 0.0f;
  m.thrunModel.additional_std_phi = 0.0f;
  return m;
}

// The action of one step: the odometry increment from `from` to `to` through MRPT's model.
mrpt::obs::CActionCollection make_action(const ces::pose2d& from, const ces::pose2d& to,
                                         const CActionRobotMovement2D::TMotionModelOptions& mm) {
  const mrpt::poses::CPose2D increment =
      mrpt::poses::CPose2D(to.x, to.y, to.theta) - mrpt::poses::CPose2D(from.x, from.y, from.theta);
  CActionRobotMovement2D act;
  act.computeFromOdometry(increment, mm);
  // The filter draws each particle's increment from this pool with
  // CPosePDFParticles::drawSingleSample, which treats exp(log_w) as probabilities summing to 1;
  // computeFromOdometry leaves every log_w at 0, with which every draw returns the pool's first
  // sample (all particles would move alike). Equal weights 1/K make the draws uniform.
  auto* pool = dynamic_cast<mrpt::poses::CPosePDFParticles*>(act.poseChange.get());
  if (!pool) throw ces::error("MRPT's Thrun model did not give a particle set");
  const double log_w = -std::log(static_cast<double>(pool->m_particles.size()));
  for (auto& p : pool->m_particles) p.log_w = log_w;
  mrpt::obs::CActionCollection actions;
  actions.insert(act);
  return actions;
}

// The scan as MRPT's, valid exactly at the beams ces::likelihood_field::select chose. MRPT lays
// N rays evenly over [-aperture/2, +aperture/2] (right to left); a log whose first beam is not at
// -(N-1) increment / 2 has the difference as the sensor's yaw on the robot.
struct scan_conversion {
  mrpt::obs::CObservation2DRangeScan::Ptr scan;
  std::size_t beams = 0;     // beams selected by CES
  std::size_t unmatched = 0; // selected endpoints with no beam of the scan (0 expected)
};

scan_conversion to_mrpt_scan(const ces::laser_scan& s, const ces::likelihood_field::beams& chosen) {
  const std::size_t n = s.ranges.size();
  scan_conversion out;
  out.scan = mrpt::obs::CObservation2DRangeScan::Create();
  auto& o = *out.scan;
  o.resizeScan(n);
  o.rightToLeft = true;
  o.aperture = static_cast<float>(s.angle_increment * static_cast<double>(n - 1));
  o.maxRange = static_cast<float>(s.max_range);
  o.sensorPose = mrpt::poses::CPose3D(
      0.0, 0.0, 0.0, s.angle_min + s.angle_increment * static_cast<double>(n - 1) / 2.0, 0.0, 0.0);
  std::vector<bool> use(n, false);
  out.beams = chosen.x.size();
  for (std::size_t k = 0; k < chosen.x.size(); ++k) {
    // The valid beam whose endpoint is the chosen one (select keeps them as floats).
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_i = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (!s.valid(i)) continue;
      const double a = s.angle(i), r = s.ranges[i];
      const double d = std::hypot(r * std::cos(a) - chosen.x[k], r * std::sin(a) - chosen.y[k]);
      if (d < best) best = d, best_i = i;
    }
    if (best_i < n && best < 1e-3)
      use[best_i] = true;
    else
      ++out.unmatched;
  }
  for (std::size_t i = 0; i < n; ++i) {
    o.setScanRange(i, static_cast<float>(s.ranges[i]));
    o.setScanRangeValidity(i, use[i]);
  }
  return out;
}

// The largest distance from a point of MRPT's cloud to the nearest endpoint CES chose (infinity
// when the counts differ): checks the aperture, beam order and sensor yaw of to_mrpt_scan.
double endpoint_offset(const mrpt::maps::CPointsMap& points,
                       const ces::likelihood_field::beams& chosen) {
  if (points.size() != chosen.x.size()) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    float px = 0, py = 0;
    points.getPoint(i, px, py);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < chosen.x.size(); ++k)
      best = std::min(best, std::hypot(double(px) - chosen.x[k], double(py) - chosen.y[k]));
    worst = std::max(worst, best);
  }
  return worst;
}

// The particles' weighted mean, the heading's the circular mean (as ces::mean of a prob<pose2d>).
mrpt::math::TPose2D weighted_mean(const mrpt::slam::CMonteCarloLocalization2D& pdf) {
  double max_log_w = -std::numeric_limits<double>::infinity();
  for (const auto& p : pdf.m_particles) max_log_w = std::max(max_log_w, p.log_w);
  double sw = 0.0, sx = 0.0, sy = 0.0, ss = 0.0, sc = 0.0;
  for (const auto& p : pdf.m_particles) {
    const double w = std::exp(p.log_w - max_log_w);
    sw += w, sx += w * p.d.x, sy += w * p.d.y;
    ss += w * std::sin(p.d.phi), sc += w * std::cos(p.d.phi);
  }
  return {sx / sw, sy / sw, std::atan2(ss, sc)};
}

int run(const run_options& opt) {
  const ces::carmen_log log = ces::read_carmen_log(opt.log);
  const ces::occupancy_grid map = opt.map.empty() ? ces::map_from_log(log) : ces::read_map(opt.map);
  const ces::likelihood_field field(map);
  const ces::odometry_alphas alphas = ces::parse_odometry_alphas(opt.odom_noise);
  const ces::mcl_plan plan =
      ces::plan_mcl_run(log, ces::parse_mcl_mode(opt.mode), alphas, opt.seed);
  const bool known_start = plan.mode == ces::mcl_mode::tracking;
  if (opt.particles < 0) throw ces::error("--particles must be at least 1");
  const std::size_t particles = opt.particles > 0 ? static_cast<std::size_t>(opt.particles)
                                                  : ces::default_particles(plan.mode);

  const frame_shift shift{map.origin.x, map.origin.y};
  COccupancyGridMap2D::Ptr grid = make_mrpt_map(map, field.params());
  const auto cache_start = std::chrono::steady_clock::now();
  fill_likelihood_cache(*grid);
  const std::chrono::duration<double> cache_time = std::chrono::steady_clock::now() - cache_start;

  // MRPT's filter, its motion model and resetUniformFreeSpace all draw from this generator.
  mrpt::random::getRandomGenerator().randomize(
      static_cast<std::uint32_t>(opt.seed ^ (opt.seed >> 32)));

  mrpt::bayes::CParticleFilter pf;
  pf.m_options.PF_algorithm = mrpt::bayes::CParticleFilter::pfStandardProposal;
  pf.m_options.resamplingMethod = mrpt::bayes::CParticleFilter::prMultinomial;
  pf.m_options.adaptiveSampleSize = false;
  pf.m_options.BETA = 0.5;
  pf.m_options.sampleSize = particles;
  pf.m_options.powFactor = 1.0;

  mrpt::slam::CMonteCarloLocalization2D pdf(particles);
  pdf.options.metricMap = grid;
  if (known_start)
    pdf.resetDeterministic(shift.to_mrpt(plan.start), particles);
  else
    // The free cells as CES counts them are the cells MRPT holds at free-probability 1.
    pdf.resetUniformFreeSpace(grid.get(), 0.7, static_cast<int>(particles));

  const CActionRobotMovement2D::TMotionModelOptions motion = thrun_options(
      opt.filter_noise.empty() ? alphas : ces::parse_odometry_alphas(opt.filter_noise));
  ces::mcl_scorer scorer(plan);
  std::chrono::duration<double> filter_time{0};
  ces::pose2d last_odometry = plan.start;
  std::size_t beams = 0, unmatched = 0, evaluated = 0;
  double worst_offset = 0.0; // metres: MRPT's beam endpoints against CES's, robot frame
  // The scan's point cloud, which MRPT's likelihood field builds on first use and caches in the
  // observation. It would build it dropping points closer than half a cell to the last one kept
  // and every point that follows an invalid beam, which with the chosen beams between unchosen
  // (invalid) ones drops all but the first and last; built first with no minimum distance, it
  // holds every chosen beam.
  mrpt::maps::CPointsMap::TInsertionOptions aux_options;
  aux_options.minDistBetweenLaserPoints = 0.0f;
  aux_options.isPlanarMap = true;
  aux_options.horizontalTolerance = grid->insertionOptions.horizontalTolerance;

  for (const ces::mcl_step& step : plan.steps) {
    const auto start = std::chrono::steady_clock::now();
    const ces::laser_scan& scan = log.scans[step.scan].scan;
    const ces::likelihood_field::beams chosen = field.select(scan);
    const scan_conversion conv = to_mrpt_scan(scan, chosen);
    const auto* points = conv.scan->buildAuxPointsMap<mrpt::maps::CPointsMap>(&aux_options);
    mrpt::obs::CSensoryFrame sf;
    sf.insert(conv.scan);
    const mrpt::obs::CActionCollection actions = make_action(last_odometry, step.odometry, motion);
    last_odometry = step.odometry;
    pf.executeOn(pdf, &actions, &sf);
    const ces::pose2d estimate = shift.to_ces(weighted_mean(pdf));
    filter_time += std::chrono::steady_clock::now() - start;
    scorer.add(estimate);

    // The beams MRPT's likelihood saw are CES's: as many, at the same endpoints.
    beams += conv.beams;
    unmatched += conv.unmatched;
    evaluated += points->size();
    worst_offset = std::max(worst_offset, endpoint_offset(*points, chosen));
  }

  const ces::mcl_report report = scorer.finish(log.path, "mrpt", particles, filter_time.count());
  std::vector<ces::pose2d> final_particles;
  final_particles.reserve(pdf.m_particles.size());
  for (const auto& p : pdf.m_particles) final_particles.push_back(shift.to_ces(p.d));
  ces::write_mcl_outputs(opt.out, plan, map, scorer, report, final_particles);
  std::printf("%s: %zu scans, position RMSE %.3f m, max %.3f m, lost %.1f%%, %.0f updates/s "
              "(mrpt, %zu particles)\n",
              report.log.c_str(), report.scans, report.position_rmse_m, report.max_error_m,
              100.0 * report.lost_fraction, report.updates_per_s, particles);
  const double steps = static_cast<double>(plan.steps.size());
  std::printf("  likelihood cache filled in %.2f s; beams per scan: CES %.2f, MRPT %.2f, endpoints "
              "within %.1g m%s\n",
              cache_time.count(), static_cast<double>(beams) / steps,
              static_cast<double>(evaluated) / steps, worst_offset,
              unmatched ? " (some CES beams matched no beam of the scan)" : "");
  if (!opt.filter_noise.empty())
    std::printf("  the filter's motion model: alphas %s (the plan's: %s)\n",
                opt.filter_noise.c_str(), opt.odom_noise.c_str());
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  run_options opt;
  opt.seed = ces::current_seed(); // 1, or CES_SEED as for ces-mcl
  const ces::odometry_alphas& a = ces::default_odometry_alphas;
  opt.odom_noise = fmt::format("{},{},{},{}", a[0], a[1], a[2], a[3]);
  CLI::App app{"MRPT 2.5's CMonteCarloLocalization2D on a laser log, with the plan, map and "
               "scoring of ces-mcl (docs/localization.md)",
               "ces_mrpt_mcl"};
  app.add_option("--log", opt.log, "the CARMEN laser log (gzip or plain)")->required();
  app.add_option("--map", opt.map, "map_server YAML of the map (default: built from the log)");
  app.add_option("--mode", opt.mode, "tracking, global or kidnapped")->capture_default_str();
  app.add_option("--particles", opt.particles,
                 "particles (default: 2000 tracking, 20000 otherwise)");
  app.add_option("--odom-noise", opt.odom_noise, "odometry noise A1,A2,A3,A4")
      ->capture_default_str();
  app.add_option("--filter-noise", opt.filter_noise,
                 "the filter's motion-model alphas A1,A2,A3,A4 (default: --odom-noise)");
  app.add_option("--seed", opt.seed, "seed of the plan's noise and of MRPT's generator")
      ->capture_default_str();
  app.add_option("--out", opt.out, "output directory: report.json, trajectory.csv, mcl.png")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ces_mrpt_mcl: error: %s (see ces_mrpt_mcl --help)\n", e.what());
    return 2;
  }
  try {
    return run(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ces_mrpt_mcl: error: %s\n", e.what());
    return 1;
  }
}
