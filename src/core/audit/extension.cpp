#include "topspin/audit/extension.h"

#include <algorithm>
#include <stdexcept>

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

int effectSharedDim(const std::string& effect, bool spin_known) {
  if (effect == "magnus") return spin_known ? 1 : 0;
  if (effect == "wind") return 2;
  if (effect == "spin_drag") return 1;  // tune's c_DS (not an audit candidate)
  for (const auto& n : sim::effectNames())
    if (n == effect) return 1;
  throw std::invalid_argument("unknown effect '" + effect + "'");
}

int effectLatentDim(const std::string& effect, bool spin_known) {
  return (effect == "magnus" && !spin_known) ? 3 : 0;
}

bool effectApplicable(const ModelSpec& spec, const std::string& effect) {
  if (has(spec.effects, effect)) return false;
  if (needsSpin(effect)) return spec.spin_known || spec.latentSpin();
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
  }
}

bool ModelSpec::latentSpin() const { return !spin_known && has(effects, "magnus"); }

int ModelSpec::sharedDim() const {
  int n = 1;
  for (const auto& e : effects) n += effectSharedDim(e, spin_known);
  return n;
}

int ModelSpec::latentDim() const { return latentSpin() ? 9 : 6; }

std::vector<double> ModelSpec::initialShared() const {
  std::vector<double> th = {base.rebound.restitution};
  for (const auto& e : effects) {
    if (e == "bounce_spin_friction") {
      th.push_back(base.rebound.friction);
    } else if (e == "spin_dependent_coefficients") {
      th.push_back(baseSdcScale(base));
    } else if (e == "spin_drag") {
      th.push_back(base.flight.c_DS);  // absolute: its base value is usually 0
    } else {
      for (int k = 0; k < effectSharedDim(e, spin_known); ++k) th.push_back(0.0);
    }
  }
  return th;
}

std::vector<std::string> ModelSpec::sharedNames() const {
  std::vector<std::string> n = {"restitution"};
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
    }
  }
  return n;
}

physics::Model ModelSpec::model(const double* th) const {
  physics::Model m = base;
  m.rebound.restitution = th[0];
  int k = 1;
  for (const auto& e : effects) {
    if (e == "magnus" && !spin_known) continue;  // latent spin: nothing shared
    if (e == "wind") {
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
  int k = 1;
  for (const auto& e : effects) {
    if (e == effect) return effectSharedDim(e, spin_known) > 0 ? k : -1;
    k += effectSharedDim(e, spin_known);
  }
  return -1;
}

ModelSpec ModelSpec::with(const std::string& effect) const {
  ModelSpec s = *this;
  s.effects.push_back(effect);
  return s;
}

}  // namespace audit
}  // namespace topspin
