#include "topspin/eval/accuracy_001.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "topspin/estimation/cramer_rao.h"

namespace topspin {
namespace eval {
namespace accuracy {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// How a method's bounce was scored on one shot.
enum BounceKind { kOnTable, kOffTable, kLowestPoint, kNoEstimate };

/// The floors: spin known; spin from the trajectory with our estimator's prior, with a zero-mean
/// isotropic Gaussian prior of the protocol's spin population's covariance (Bayesian bounds for
/// spins drawn from that Gaussian), and without any prior.
enum FloorId { kFloorSpinKnown, kFloorPrior, kFloorPopulation, kFloorNoPrior, kFloors };

/// Per-axis RMS [rad/s] of spins of uniform magnitude in [lo, hi] about uniform axes:
/// E|ω|² = (hi³ - lo³) / (3 (hi - lo)), a third of it per axis.
double populationSigma(double lo, double hi) {
  return std::sqrt((hi * hi * hi - lo * lo * lo) / (3.0 * (hi - lo)) / 3.0);
}

struct Shot001 {
  int frames = 0;
  double speed = 0.0, spin = 0.0;  ///< launch speed [m/s], spin rate [rad/s]
  Eigen::Vector2d bounce[kMethods];  ///< |error| along (x), lateral (y) [m]
  BounceKind kind[kMethods];
  Eigen::Vector2d hit[kMethods];     ///< |error| lateral (y), height (z) [m]; NaN: no hit
  Eigen::Vector2d floor_bounce[kFloors], floor_hit[kFloors];  ///< mean-|error| floors [m]
};

/// Bounce error of a prediction from `state`: the first crossing of the table's contact height
/// (on the table or off it, no hitting plane), else the lowest point of the predicted arc.
Eigen::Vector2d bounceError(const physics::Model& model, const physics::BallState& state,
                            const physics::BallState& truth, BounceKind* kind) {
  const estimation::Prediction p = predictFrom(model, state, true);
  if (p.has_bounce) {
    *kind = p.bounce_on_table ? kOnTable : kOffTable;
    return (p.bounce.p - truth.p).head<2>().cwiseAbs();
  }
  *kind = kLowestPoint;
  if (p.arc.empty()) return (state.p - truth.p).head<2>().cwiseAbs();
  const auto low = std::min_element(p.arc.begin(), p.arc.end(),
                                    [](const physics::BallState& a, const physics::BallState& b) {
                                      return a.p.z() < b.p.z();
                                    });
  return (low->p - truth.p).head<2>().cwiseAbs();
}

/// Floors of one shot's window from the true initial state.
void floors(const physics::Model& model, const estimation::Observations& obs,
            const physics::BallState& initial, double sigma, const Settings& settings,
            double population_sigma, Shot001* shot) {
  const estimation::WindowInformation info =
      estimation::windowInformation(model, obs.t, estimation::toState9(initial), sigma);
  // Our estimator's prior (trajectory_fit.cpp SpinPrior, no bounce in the window): isotropic σ,
  // σ∥ along the horizontal velocity.
  const estimation::TrajectoryFitConfig fit;
  const double s = settings.spin_prior_sigma > 0 ? settings.spin_prior_sigma
                                                  : fit.spin_prior_sigma;
  const double sp = fit.spin_parallel_sigma;
  Eigen::Vector3d u(initial.v.x(), initial.v.y(), 0.0);
  u.normalize();
  const Eigen::Matrix3d prior =
      Eigen::Matrix3d::Identity() / (s * s) + u * u.transpose() * (1.0 / (sp * sp) - 1.0 / (s * s));
  estimation::PredictionRequest req;
  req.integration_dt = 0.005;
  req.horizon = 2.0;
  for (int f = 0; f < kFloors; ++f) {
    Eigen::Matrix3d prior_f = Eigen::Matrix3d::Zero();
    if (f == kFloorPrior) prior_f = prior;
    if (f == kFloorPopulation)
      prior_f = Eigen::Matrix3d::Identity() / (population_sigma * population_sigma);
    const estimation::Matrix9 bound = f == kFloorSpinKnown
                                          ? estimation::stateBound(info, true)
                                          : estimation::stateBound(info, false, prior_f);
    const estimation::Prediction p = estimation::predictionBound(model, info, bound, req);
    shot->floor_bounce[f] = Eigen::Vector2d(estimation::meanAbsoluteFloor(p.bounce_cov(0, 0)),
                                            estimation::meanAbsoluteFloor(p.bounce_cov(1, 1)));
    shot->floor_hit[f] = p.has_hit ? Eigen::Vector2d(estimation::meanAbsoluteFloor(p.hit_cov(1, 1)),
                                                     estimation::meanAbsoluteFloor(p.hit_cov(2, 2)))
                                   : Eigen::Vector2d(kNaN, kNaN);
  }
}

std::string mm2(const Eigen::Vector2d& v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.1f / %.1f", 1e3 * v.x(), 1e3 * v.y());
  return b;
}

}  // namespace

double sigma001(const Options001& o) {
  return o.noise / (o.noise_is_mean ? std::sqrt(8.0 / M_PI) : std::sqrt(3.0));
}

bool runProtocol001(const Options001& o, const Settings& settings) {
  const physics::Model model = physics::preset("zhang2014");
  sim::ShotConfig sc;
  sc.shots = o.shots;
  sc.seed = o.seed;
  sc.speed_min = 6.0;
  sc.speed_max = 10.0;
  sc.spin_min = 60.0;
  sc.spin_max = 200.0;
  sc.serve_fraction = 0.0;
  const auto initials = sim::generateShots(sc, model);
  std::mt19937_64 rng(o.seed + 7);
  const double sigma = sigma001(o);
  Settings world = settings;  // the covariance against this world's spin population
  world.population_given = true;
  world.spin_population = flownPopulation(sc, model, 400, o.seed + 1000003, true);
  std::vector<Shot001> shots;
  for (size_t s = 0; s < initials.size(); ++s) {
    const sim::ShotTruth truth = sim::flyShot("s", initials[s], model);
    if (!truth.has_bounce || !truth.has_hit) continue;
    // Observed from launch (the shots start behind the opponent's end line, as 001's position
    // cameras see the ball from the opponent's racket on).
    const estimation::Observations all =
        measureShot(truth, model, 120.0, sigma, rng, truth.hit.before.t);
    // Frames before the ball passes 1/4 of the table's length (001 section VI, Fig. 9): from the
    // opponent's end line (default), or (cut_from_start) 1/4 length flown from the first frame.
    const double quarter = 0.5 * model.table.halfLength();
    size_t n = 0;
    if (o.cut_from_start) {
      while (n < all.size() && std::abs(all.p[n].x() - all.p[0].x()) < quarter) ++n;
    } else {
      while (n < all.size() && all.p[n].x() > model.table.halfLength() - quarter) ++n;
    }
    Online on(model, initials[s].w, sigma, world);
    on.events = truth.flight.events;
    for (size_t k = 0; k < n; ++k) on.add(all.t[k], all.p[k]);
    Shot001 shot;
    shot.frames = static_cast<int>(n);
    shot.speed = initials[s].v.norm();
    shot.spin = initials[s].w.norm();
    for (int m = 0; m < kMethods; ++m) {
      shot.bounce[m].setConstant(kNaN);
      shot.hit[m].setConstant(kNaN);
      shot.kind[m] = kNoEstimate;
      const estimation::TrajectoryEstimate e =
          m == kNakashima ? estimation::nakashimaEstimate(on.obs, model) : on.estimate(m);
      if (!e.ok) continue;
      shot.bounce[m] = bounceError(model, e.state, truth.bounce.before, &shot.kind[m]);
      const estimation::Prediction pred = predictFrom(model, e.state);
      if (pred.has_hit)
        shot.hit[m] = (pred.hit.p - truth.hit.before.p).tail<2>().cwiseAbs();
    }
    floors(model, on.obs, truth.initial, sigma, settings,
           populationSigma(sc.spin_min, sc.spin_max), &shot);
    shots.push_back(shot);
  }

  // Means over every shot; how many were scored off the table, at the lowest point, or not at
  // all (no estimate), and over how many shots the hit means are.
  std::vector<int> frames;
  for (const auto& s : shots) frames.push_back(s.frames);
  std::sort(frames.begin(), frames.end());
  std::printf("001 Table I: %zu shots at 6-10 m/s, spin 60-200 rad/s about random axes, 120 fps, "
              "%.1f mm as the %s 3-D error (sigma %.2f mm per axis); observed from launch (1.5-2.4 "
              "m behind the net) to the last frame before %s: %d-%d frames (median %d)\n",
              shots.size(), 1e3 * o.noise, o.noise_is_mean ? "mean" : "RMS", 1e3 * sigma,
              o.cut_from_start ? "1/4 of the table's length flown"
                               : "the ball passes 1/4 of the table from the opponent's end line",
              frames.empty() ? 0 : frames.front(), frames.empty() ? 0 : frames.back(),
              frames.empty() ? 0 : frames[frames.size() / 2]);
  std::printf("  (001's frame: the ball flies along +y, so its bounce x/y is our lateral/along "
              "and its hit x/z our lateral/height; paper's Method 1/2/3 in brackets)\n");
  std::printf("  %-54s | %-30s | %-28s | %s\n", "method", "bounce along / lateral mm",
              "hit lateral / height mm", "bounce scored");
  const char* paper_b[kMethods] = {"M1 78.6 / 65.9", "", "", "M2 36.4 / 35.6", "M3 21.6 / 13.2",
                                   "M3 21.6 / 13.2"};
  const char* paper_h[kMethods] = {"M1 141.7 / 29.4", "", "", "M2 46.6 / 39.1", "M3 18.6 / 20.6",
                                   "M3 18.6 / 20.6"};
  Eigen::Vector2d mean_b[kMethods];
  for (int m = 0; m < kMethods; ++m) {
    Eigen::Vector2d sb = Eigen::Vector2d::Zero(), sh = Eigen::Vector2d::Zero();
    int nb = 0, nh = 0, count[4] = {0, 0, 0, 0};
    for (const auto& s : shots) {
      ++count[s.kind[m]];
      if (s.bounce[m].allFinite()) {
        sb += s.bounce[m];
        ++nb;
      }
      if (s.hit[m].allFinite()) {
        sh += s.hit[m];
        ++nh;
      }
    }
    mean_b[m] = nb ? Eigen::Vector2d(sb / nb) : Eigen::Vector2d(kNaN, kNaN);
    char b[96], h[96], k[128];
    std::snprintf(b, sizeof b, "%s%s%s%s", nb ? mm2(sb / nb).c_str() : "-", *paper_b[m] ? " (" : "",
                  paper_b[m], *paper_b[m] ? ")" : "");
    std::snprintf(h, sizeof h, "%s%s%s%s", nh ? mm2(sh / nh).c_str() : "-", *paper_h[m] ? " (" : "",
                  paper_h[m], *paper_h[m] ? ")" : "");
    std::snprintf(k, sizeof k, "%d on table, %d off, %d lowest point, %d no estimate; hit %d/%zu",
                  count[kOnTable], count[kOffTable], count[kLowestPoint], count[kNoEstimate], nh,
                  shots.size());
    std::printf("  %-54s | %-30s | %-28s | %s\n", kMethodNames[m], b, h, k);
  }
  const estimation::TrajectoryFitConfig fit;
  char prior_name[96];
  std::snprintf(prior_name, sizeof prior_name,
                "floor: spin from trajectory, prior %.0f/%.0f rad/s (ours)",
                settings.spin_prior_sigma > 0 ? settings.spin_prior_sigma : fit.spin_prior_sigma,
                fit.spin_parallel_sigma);
  char population_name[96];
  std::snprintf(population_name, sizeof population_name,
                "floor: spin from trajectory, prior %.0f rad/s (spins)",
                populationSigma(sc.spin_min, sc.spin_max));
  const char* floor_names[kFloors] = {"floor: spin known (Cramer-Rao bound)", prior_name,
                                      population_name, "floor: spin from trajectory, no prior"};
  Eigen::Vector2d floor_b[kFloors];
  for (int f = 0; f < kFloors; ++f) {
    Eigen::Vector2d sb = Eigen::Vector2d::Zero(), sh = Eigen::Vector2d::Zero();
    int nh = 0;
    for (const auto& s : shots) {
      sb += s.floor_bounce[f];
      if (s.floor_hit[f].allFinite()) {
        sh += s.floor_hit[f];
        ++nh;
      }
    }
    floor_b[f] = shots.empty() ? Eigen::Vector2d(kNaN, kNaN) : Eigen::Vector2d(sb / shots.size());
    std::printf("  %-54s | %-30s | %-28s | sqrt(2/pi) sigma of the bound, mean over shots\n",
                floor_names[f], mm2(floor_b[f]).c_str(), nh ? mm2(sh / nh).c_str() : "-");
  }
  if (o.detail) {
    std::printf("  per shot: frames, speed m/s, spin rad/s | bounce along/lateral mm: ours, ours "
                "true spin, EKF | floors: spin known, our prior, spins' prior, no prior\n");
    for (size_t i = 0; i < shots.size(); ++i) {
      const Shot001& s = shots[i];
      std::printf("  %2zu %3d %5.2f %5.1f | %s, %s, %s | %s, %s, %s, %s\n", i, s.frames,
                  s.speed, s.spin, mm2(s.bounce[kOurs]).c_str(),
                  mm2(s.bounce[kOursTrueSpin]).c_str(), mm2(s.bounce[kEkfTrueSpin]).c_str(),
                  mm2(s.floor_bounce[0]).c_str(), mm2(s.floor_bounce[1]).c_str(),
                  mm2(s.floor_bounce[2]).c_str(), mm2(s.floor_bounce[3]).c_str());
    }
  }
  const bool ours_met = mean_b[kOurs].maxCoeff() <= 0.020;
  const bool observed_met = mean_b[kOursTrueSpin].maxCoeff() <= 0.010;
  std::printf("  targets (means over all shots): spin from the trajectory <= 20 mm: ours %s (floor "
              "%s with the spins' prior, %s without); observed spin <= 10 mm: ours true spin %s, "
              "EKF %s (floor %s)\n",
              ours_met ? "met" : "NOT met", mm2(floor_b[kFloorPopulation]).c_str(),
              mm2(floor_b[kFloorNoPrior]).c_str(),
              observed_met ? "met" : "NOT met",
              mean_b[kEkfTrueSpin].maxCoeff() <= 0.010 ? "met" : "NOT met",
              mm2(floor_b[kFloorSpinKnown]).c_str());
  return ours_met && observed_met;
}

}  // namespace accuracy
}  // namespace eval
}  // namespace topspin
