#include "topspin/audit/extension.h"

#include <algorithm>
#include <stdexcept>

#include <ceres/rotation.h>

#include "topspin/sim/effects.h"

namespace topspin {
namespace audit {

namespace {
bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}
bool needsSpin(const std::string& e) {
  return e == "spin_dependent_coefficients" || e == "spin_decay" || e == "spin_drag";
}
/// b-scale c of the spin-axis-dependent coefficients: b_D = c * 0.065 (002 eq 3).
double baseSdcScale(const physics::Model& m) {
  return m.flight.aero == physics::AeroKind::kSpinAxisDependent ? m.flight.b_D / 0.065 : 0.0;
}
}  // namespace

const std::vector<std::string>& lawNames() {
  static const std::vector<std::string> n = {"sliding_rolling", "per_axis_restitution",
                                             "linear_001"};
  return n;
}

std::vector<std::string> lawParameterNames(const std::string& law) {
  if (law.empty()) return {"restitution"};
  if (law == "sliding_rolling")
    return {"rebound_law.e", "rebound_law.mu", "rebound_law.restitution_slope"};
  if (law == "per_axis_restitution") return {"rebound_law.k_t", "rebound_law.e"};
  if (law == "linear_001") return {"rebound_law.b_x", "rebound_law.e"};
  throw std::invalid_argument("unknown rebound law '" + law + "'");
}

bool isSpinEffect(const std::string& e) {
  return e == "magnus" || e == "spin_decay" || e == "spin_dependent_coefficients" ||
         e == "bounce_spin_friction";
}

int effectSharedDim(const std::string& effect, bool spin_known) {
  if (effect == "magnus") return spin_known ? 1 : 0;
  if (effect == "wind") return 2;
  if (effect == "spin_drag") return 1;  // tune's c_DS (not an audit candidate)
  if (effect == "spin_measurement_frame") return 4;  // rotation vector, signed scale
  if (effect == "spin_scale") return 1;              // the frame test's scale alone
  for (const auto& n : sim::effectNames())
    if (n == effect) return 1;
  throw std::invalid_argument("unknown effect '" + effect + "'");
}

int effectLatentDim(const std::string& effect, bool spin_known) {
  return (effect == "magnus" && !spin_known) ? 3 : 0;
}

bool effectApplicable(const ModelSpec& spec, const std::string& effect) {
  if (has(spec.effects, effect)) return false;
  if (effect == "spin_measurement_frame" || effect == "spin_scale")
    return spec.spin_known && !spec.latentSpin() && !spec.mapsSpin();
  if (effect == "magnus") return !spec.latent_spin;  // a latent spin absorbs a k_m scale
  if (needsSpin(effect)) return spec.spin_known || spec.latentSpin();
  if (effect == "bounce_spin_friction" || effect == "restitution_speed_dependence") {
    if (!spec.law.empty()) return false;  // per-axis / 001: no μ, no slope; ours: fitted
    const auto k = spec.base.rebound.kind;
    return k == rebound::ReboundKind::kSlidingRolling || k == rebound::ReboundKind::kChenFriction;
  }
  return true;
}

void effectBounds(const std::string& effect, int, double* lo, double* hi) {
  *lo = -1e3;
  *hi = 1e3;
  if (effect == "drag" || effect == "magnus") {
    *lo = -0.95;  // scale 1 + s stays positive
    *hi = 5.0;
  } else if (effect == "bounce_spin_friction") {
    *lo = 0.0;
    *hi = 2.0;
  } else if (effect == "spin_decay") {
    *lo = -5.0;
    *hi = 50.0;
  } else if (effect == "wind") {
    *lo = -15.0;
    *hi = 15.0;
  } else if (effect == "gravity_bias") {
    *lo = -5.0;
    *hi = 5.0;
  } else if (effect == "table_offset") {
    *lo = -0.2;
    *hi = 0.2;
  } else if (effect == "restitution_speed_dependence") {
    *lo = -0.3;
    *hi = 0.3;
  } else if (effect == "spin_dependent_coefficients") {
    *lo = -10.0;
    *hi = 10.0;
  } else if (effect == "spin_drag") {
    *lo = 0.0;  // c_DS, absolute (validate: >= 0)
    *hi = 5.0;
  } else if (effect == "spin_measurement_frame") {
    *lo = -4.0;  // rotation vector [rad] (|r| = pi is a half turn), then the signed scale
    *hi = 4.0;
  } else if (effect == "spin_scale") {
    *lo = 0.0;  // a scale alone: a negative one would be a sign convention (a frame)
    *hi = 4.0;
  }
}

bool ModelSpec::latentSpin() const {
  return latent_spin || (!spin_known && has(effects, "magnus"));
}

int ModelSpec::lawDim() const { return static_cast<int>(lawParameterNames(law).size()); }

int ModelSpec::sharedDim() const {
  int n = lawDim();
  for (const auto& e : effects) n += effectSharedDim(e, spin_known);
  return n;
}

int ModelSpec::latentDim() const { return latentSpin() ? 9 : 6; }

std::vector<double> ModelSpec::initialShared() const {
  const rebound::ReboundParams& r = base.rebound;
  std::vector<double> th;
  if (law.empty()) {
    th = {r.restitution};
  } else if (law == "sliding_rolling") {
    const bool friction_law = r.kind == rebound::ReboundKind::kSlidingRolling ||
                              r.kind == rebound::ReboundKind::kChenFriction;
    th = {friction_law ? r.restitution : 0.93, friction_law ? r.friction : 0.25,
          friction_law ? r.restitution_slope : 0.0};
  } else if (law == "per_axis_restitution") {
    th = r.kind == rebound::ReboundKind::kChenLinear ? std::vector<double>{r.kx, -r.kz}
                                                      : std::vector<double>{0.7, r.restitution};
  } else if (law == "linear_001") {
    th = r.kind == rebound::ReboundKind::kZhangLinear
             ? std::vector<double>{r.b1.x(), -r.b3}
             : std::vector<double>{rebound::ReboundParams{}.b1.x(), r.restitution};
  } else {
    lawParameterNames(law);  // throws for an unknown law
  }
  for (const auto& e : effects) {
    if (e == "bounce_spin_friction") {
      th.push_back(base.rebound.friction);
    } else if (e == "spin_dependent_coefficients") {
      th.push_back(baseSdcScale(base));
    } else if (e == "spin_drag") {
      th.push_back(base.flight.c_DS);  // absolute: its base value is usually 0
    } else if (e == "spin_measurement_frame") {
      th.insert(th.end(), {0.0, 0.0, 0.0, 1.0});  // the identity
    } else if (e == "spin_scale") {
      th.push_back(1.0);
    } else {
      for (int k = 0; k < effectSharedDim(e, spin_known); ++k) th.push_back(0.0);
    }
  }
  return th;
}

std::vector<std::string> ModelSpec::sharedNames() const {
  std::vector<std::string> n = lawParameterNames(law);
  for (const auto& e : effects) {
    if (e == "drag" || (e == "magnus" && spin_known)) {
      n.push_back(e + ".scale_change");
    } else if (e == "wind") {
      n.push_back("wind.x");
      n.push_back("wind.y");
    } else if (e == "spin_dependent_coefficients") {
      n.push_back(e + ".b_scale");
    } else if (e == "spin_decay") {
      n.push_back(e + ".lambda_added");
    } else if (e == "spin_drag") {
      n.push_back(e + ".c_DS");
    } else if (e == "gravity_bias") {
      n.push_back(e + ".delta_g");
    } else if (e == "table_offset") {
      n.push_back(e + ".delta_z");
    } else if (e == "bounce_spin_friction") {
      n.push_back(e + ".mu");
    } else if (e == "restitution_speed_dependence") {
      n.push_back(e + ".slope_added");
    } else if (e == "spin_measurement_frame") {
      for (const char* q : {".rx", ".ry", ".rz", ".scale"}) n.push_back(e + q);
    } else if (e == "spin_scale") {
      n.push_back(e + ".scale");
    }
  }
  return n;
}

void ModelSpec::bounds(int i, double* lo, double* hi) const {
  const int nl = lawDim();
  if (i < nl) {
    const std::string name = lawParameterNames(law)[static_cast<size_t>(i)];
    if (name == "rebound_law.mu") {
      *lo = 0.0;
      *hi = 2.0;
    } else if (name == "rebound_law.restitution_slope") {
      *lo = -0.3;
      *hi = 0.3;
    } else if (name == "rebound_law.k_t" || name == "rebound_law.b_x") {
      *lo = 0.0;
      *hi = 1.2;
    } else {  // a restitution
      *lo = 0.3;
      *hi = 1.1;
    }
    return;
  }
  int k = nl;
  for (const auto& e : effects) {
    const int n = effectSharedDim(e, spin_known);
    if (i < k + n) {
      effectBounds(e, i - k, lo, hi);
      return;
    }
    k += n;
  }
  *lo = -1e3;
  *hi = 1e3;
}

bool parseDerivatives(const std::string& s, Derivatives* d) {
  if (s == "automatic") {
    *d = Derivatives::kAutomatic;
  } else if (s == "everywhere") {
    *d = Derivatives::kEverywhere;
  } else if (s == "numeric") {
    *d = Derivatives::kNumeric;
  } else {
    return false;
  }
  return true;
}

physics::Model ModelSpec::model(const double* th) const {
  physics::Model m = base;
  rebound::ReboundParams& r = m.rebound;
  if (law.empty()) {
    r.restitution = th[0];
  } else if (law == "sliding_rolling") {
    if (r.kind != rebound::ReboundKind::kChenFriction) r.kind = rebound::ReboundKind::kSlidingRolling;
    r.restitution = th[0];
    r.friction = th[1];
    r.restitution_slope = th[2];
  } else if (law == "per_axis_restitution") {
    r.kind = rebound::ReboundKind::kChenLinear;  // 000 eq 36-37, offsets 0
    r.kx = r.ky = th[0];
    r.kz = -th[1];
    r.cx = r.cy = r.cz = 0.0;
  } else if (law == "linear_001") {
    if (r.kind != rebound::ReboundKind::kZhangLinear) {
      const rebound::ReboundParams d;  // 001's b1..b6
      r.b1 = d.b1;
      r.b2 = d.b2;
      r.b4 = d.b4;
      r.b5 = d.b5;
      r.b6 = d.b6;
      r.kind = rebound::ReboundKind::kZhangLinear;
    }
    r.b1.x() = r.b2.x() = th[0];  // 001 eq 20
    r.b3 = -th[1];
  }
  int k = lawDim();
  for (const auto& e : effects) {
    if (e == "magnus" && !spin_known) continue;  // latent spin: nothing shared
    if (e == "spin_measurement_frame" || e == "spin_scale") {
      k += effectSharedDim(e, spin_known);  // acts on the measured spin: spinMap()
    } else if (e == "wind") {
      m.flight.wind += Eigen::Vector3d(th[k], th[k + 1], 0.0);
      k += 2;
    } else if (e == "bounce_spin_friction") {
      m.rebound.friction = th[k++];
    } else {
      sim::applyEffect(&m, e, th[k++]);  // drag, magnus, sdc, decay, gravity, table, slope
    }
  }
  return m;
}

int ModelSpec::offsetOf(const std::string& effect) const {
  int k = lawDim();
  for (const auto& e : effects) {
    if (e == effect) return effectSharedDim(e, spin_known) > 0 ? k : -1;
    k += effectSharedDim(e, spin_known);
  }
  return -1;
}

bool ModelSpec::mapsSpin() const {
  return spin_known && (has(effects, "spin_measurement_frame") || has(effects, "spin_scale"));
}

Eigen::Matrix3d ModelSpec::spinMap(const double* th) const {
  if (!mapsSpin() || th == nullptr) return Eigen::Matrix3d::Identity();
  const int fo = offsetOf("spin_measurement_frame");
  if (fo >= 0) {
    double r[9];  // column-major
    ceres::AngleAxisToRotationMatrix(th + fo, r);
    return th[fo + 3] * Eigen::Map<const Eigen::Matrix3d>(r);
  }
  return th[offsetOf("spin_scale")] * Eigen::Matrix3d::Identity();
}

ModelSpec ModelSpec::with(const std::string& effect) const {
  ModelSpec s = *this;
  s.effects.push_back(effect);
  return s;
}

}  // namespace audit
}  // namespace topspin
