#include "topspin/audit/hidden_effect.h"

namespace topspin {
namespace audit {

physics::Model experimentBase() {
  physics::Model m = physics::preset("topspin");
  physics::FlightParams& f = m.flight;
  // The inverse of sim::applyEffect's conversion: k_d = ρ S a_D / 2m, k_m = ρ V a_M / m
  // (002 eq 1 with cos φ terms dropped: the flight law's factors at cos φ = 0, no spin drag).
  const physics::AeroFactors k =
      physics::aeroFactorsAt<double, double>(physics::flightCoefficients(f), 0.0, 0.0);
  f.k_d = k.k_d;
  f.k_m = k.k_m;
  f.aero = physics::AeroKind::kConstant;
  m.name = "audit_experiment_base";
  return m;
}

std::vector<io::Trajectory> simulateExperiment(const physics::Model& truth,
                                               const ExperimentConfig& config) {
  sim::ShotConfig shots;
  shots.shots = config.shots;
  shots.seed = config.seed;
  shots.speed_min = 4.0;
  shots.speed_max = 14.0;
  shots.spin_min = 0.0;
  shots.spin_max = 500.0;
  shots.spin_axes = "any";
  sim::MeasurementConfig meas;
  meas.rate_hz = config.rate_hz;
  meas.noise_sigma = config.noise_sigma;
  std::vector<io::Trajectory> out;
  for (auto& s : sim::simulate(shots, meas, truth)) out.push_back(std::move(s.measured));
  return out;
}

}  // namespace audit
}  // namespace topspin

#include <cmath>
#include <random>
#include <sstream>

#include <Eigen/Geometry>

#include "topspin/sim/effects.h"

namespace topspin {
namespace audit {

namespace {

/// Hidden-effect sizes a real setup shows (magnitude range; random sign where both make sense).
struct Range {
  double lo, hi;
  bool signed_;
};
const Range& rangeOf(const std::string& e) {
  static const std::vector<std::pair<std::string, Range>> r = {
      {"drag", {0.12, 0.30, true}},                          // k_d off by 12-30 %
      {"magnus", {0.15, 0.40, true}},                        // k_m off by 15-40 %
      {"spin_dependent_coefficients", {0.6, 1.6, false}},    // 0.6-1.6 x 002's b_D, b_M
      {"spin_decay", {0.3, 1.5, false}},                     // λ [1/s]
      {"wind", {0.4, 2.0, false}},                           // [m/s], random direction
      {"gravity_bias", {0.15, 0.40, true}},                  // [m/s^2]
      {"table_offset", {0.005, 0.020, true}},                // [m] on top of the world's
      {"bounce_spin_friction", {0.08, 0.22, true}},          // μ = 0.25 ± this
      {"restitution_speed_dependence", {0.02, 0.06, true}},  // [s/m]
      {"spin_measurement_frame", {20.0, 90.0, false}},       // rotation [deg]
  };
  for (const auto& kv : r)
    if (kv.first == e) return kv.second;
  throw std::invalid_argument("no size range for effect '" + e + "'");
}

bool spinEffect(const std::string& e) {
  return e == "magnus" || e == "spin_decay" || e == "spin_dependent_coefficients" ||
         e == "bounce_spin_friction" || e == "spin_measurement_frame";
}

}  // namespace

const std::vector<std::string>& worldEffects() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> n = sim::effectNames();
    n.push_back("spin_measurement_frame");
    return n;
  }();
  return v;
}

std::string World::describe() const {
  std::ostringstream os;
  os.precision(3);
  os << "world " << seed << ": law " << law << ", drag x" << drag_scale << ", table " << table_dz * 1e3 << " mm, spin "
     << spin_max << " rad/s" << (spin_columns ? " (measured)" : " (unknown)") << ", hidden "
     << (hidden.empty() ? "none" : hidden);
  if (!hidden.empty()) os << " " << hidden_size;
  return os.str();
}

World randomWorld(std::uint64_t seed, const WorldOptions& o) {
  std::mt19937_64 rng(seed * 2654435761ULL + 17);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto uni = [&](double a, double b) { return a + (b - a) * U(rng); };
  World w;
  w.seed = seed;
  static const std::vector<std::string> laws = {"sliding_rolling", "per_axis_restitution",
                                                "linear_001", "speed_dependent_restitution"};
  // The hidden effect first: it constrains the rest.
  if (o.hidden == "none") {
    w.hidden.clear();
  } else if (!o.hidden.empty()) {
    w.hidden = o.hidden;
  } else if (U(rng) >= o.none_fraction) {
    w.hidden = worldEffects()[rng() % worldEffects().size()];
  }
  const bool friction_only =
      w.hidden == "bounce_spin_friction" || w.hidden == "restitution_speed_dependence";
  if (!o.law.empty()) {
    w.law = o.law;
  } else if (friction_only) {
    w.law = "sliding_rolling";
  } else {
    w.law = laws[rng() % laws.size()];
  }
  static const double spins[4] = {0.0, 150.0, 300.0, 500.0};
  int si = o.spin_range >= 0 ? o.spin_range : static_cast<int>(rng() % 4);
  if (spinEffect(w.hidden) && si < 2) si = 2 + static_cast<int>(rng() % 2);
  w.spin_max = spins[std::clamp(si, 0, 3)];
  w.spin_columns = o.spin_columns >= 0 ? o.spin_columns == 1 : U(rng) < 0.5;
  if (w.hidden == "magnus" || w.hidden == "spin_measurement_frame") w.spin_columns = true;
  w.spin_noise = w.spin_columns ? 5.0 : 0.0;
  w.drag_scale = uni(0.9, 1.1);
  w.table_dz = uni(-0.03, 0.03);

  physics::Model m = experimentBase();
  m.name = "world_" + std::to_string(seed);
  m.flight.k_d *= w.drag_scale;  // constant aero: k_d is the drag
  m.table.surface_z += w.table_dz;
  rebound::ReboundParams& r = m.rebound;
  if (w.law == "sliding_rolling" || w.law == "speed_dependent_restitution") {
    r.restitution = uni(0.88, 0.95);
    if (w.law == "speed_dependent_restitution") r.restitution_slope = uni(-0.06, -0.03);
  } else if (w.law == "per_axis_restitution") {
    r.kind = rebound::ReboundKind::kChenLinear;
    r.kx = r.ky = uni(0.6, 0.85);
    r.kz = -uni(0.85, 0.95);
    r.cx = r.cy = r.cz = 0.0;
  } else if (w.law == "linear_001") {
    r.kind = rebound::ReboundKind::kZhangLinear;
    r.b1.x() = r.b2.x() = uni(0.65, 0.8);
    r.b3 = -uni(0.88, 0.97);
  } else {
    throw std::invalid_argument("unknown world law '" + w.law + "'");
  }
  if (!w.hidden.empty()) {
    const Range& rg = rangeOf(w.hidden);
    double size = uni(rg.lo, rg.hi);
    if (rg.signed_ && U(rng) < 0.5) size = -size;
    // A hidden table offset acts on top of the world's own table height, which the audit's
    // base does not have either: drawn against it, it could cancel it (world 40010: -10.7 mm
    // on +13.1 mm left 2.4 mm, below the effect's own range). So it takes the sign of the
    // world's height: the table ends |table_dz| + |size| from the base's, never closer than
    // the range's 5 mm. (The sign draw above is still made, so every other draw of the seed
    // stays as it was.)
    if (w.hidden == "table_offset") size = std::copysign(std::abs(size), w.table_dz);
    const double th = 6.283185307179586 * U(rng);
    if (w.hidden == "spin_measurement_frame") {
      // Half the draws a rotation of `size` degrees about a random axis, half a sign
      // convention: the spin negated, or x and y swapped (a sensor mounted differently).
      if (U(rng) < 0.5) {
        Eigen::Vector3d axis(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
        w.spin_frame = Eigen::AngleAxisd(size * 3.14159265358979323846 / 180.0,
                                         axis.normalized())
                           .toRotationMatrix();
      } else if (U(rng) < 0.5) {
        w.spin_frame = -Eigen::Matrix3d::Identity();
        size = -1.0;
      } else {
        w.spin_frame << 0, 1, 0, 1, 0, 0, 0, 0, 1;
        size = -2.0;
      }
    } else if (w.hidden == "bounce_spin_friction") {
      size += m.rebound.friction;
      sim::applyEffect(&m, w.hidden, size);
    } else {
      sim::applyEffect(&m, w.hidden, size, Eigen::Vector3d(std::cos(th), std::sin(th), 0));
    }
    w.hidden_size = size;
  }
  w.truth = m;
  return w;
}

std::vector<io::Trajectory> simulateWorld(const World& w, int shots) {
  const std::uint64_t seed = w.seed * 7 + 1;
  sim::ShotConfig sc;
  sc.shots = shots;
  sc.seed = seed;
  sc.speed_min = 4.0;
  sc.speed_max = 14.0;
  sc.spin_min = 0.0;
  sc.spin_max = w.spin_max;
  sc.spin_axes = "any";
  sim::MeasurementConfig meas;
  meas.rate_hz = 150.0;
  meas.noise_sigma = 0.002;
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<io::Trajectory> out;
  for (auto& s : sim::simulate(sc, meas, w.truth)) {
    io::Trajectory tr = std::move(s.measured);
    tr.has_spin = w.spin_columns;
    if (w.spin_columns)
      tr.spin = w.spin_frame * tr.spin + w.spin_noise * Eigen::Vector3d(N(rng), N(rng), N(rng));
    out.push_back(std::move(tr));
  }
  return out;
}

bool isBaseFinding(const World& w, const std::string& e) {
  if (e == "rebound_law" || e == "drag" || e == "table_offset") return true;
  return e == "restitution_speed_dependence" && w.law == "speed_dependent_restitution";
}

std::string firstNamed(const World& w, const std::vector<Finding>& findings) {
  for (const auto& f : findings)
    if (!isBaseFinding(w, f.effect)) return f.effect;
  for (const auto& f : findings)
    if (f.effect == w.hidden) return f.effect;
  return "none";
}

}  // namespace audit
}  // namespace topspin
