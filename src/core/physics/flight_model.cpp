#include "topspin/physics/flight_model.h"

#include <cmath>
#include <sstream>
#include <string>

namespace topspin {
namespace physics {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

AeroFactors aeroFactors(const FlightParams& params, const Eigen::Vector3d& u,
                        const Eigen::Vector3d& w) {
  AeroFactors f;
  if (params.aero == AeroKind::kConstant) {
    f.k_d = params.k_d;
    f.k_m = params.k_m;
    return f;
  }
  // 002 eq (1) and (3): m p'' = -mg - ½ ρ S C_D |u| u + ρ V C_M ω × u
  const double r = params.ball.radius;
  const double m = params.ball.mass;
  const double area = kPi * r * r;               // S_b
  const double volume = 4.0 / 3.0 * kPi * r * r * r;  // V_b
  const double c = cosPhi(u, w);
  double c_d = params.a_D + params.b_D * c;  // 002 eq (3)
  if (params.c_DS != 0.0) c_d += params.c_DS * spinParameter(r, u, w);  // + c_DS r|ω|/|u|
  const double c_m = params.a_M + params.b_M * c;
  f.k_d = 0.5 * params.rho * area * c_d / m;
  f.k_m = params.rho * volume * c_m / m;
  return f;
}

Eigen::Vector3d acceleration(const FlightParams& params, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& w) {
  const Eigen::Vector3d u = v - params.wind;  // air-relative velocity
  double g = params.gravity;
  if (params.buoyancy) {
    // 000 eq (2): F_b = -m_b g, m_b = ρ V
    const double r = params.ball.radius;
    g -= params.rho * (4.0 / 3.0 * kPi * r * r * r) * params.gravity / params.ball.mass;
  }
  Eigen::Vector3d a(0.0, 0.0, -g);
  if (!params.drag && !params.magnus) return a;
  const AeroFactors f = aeroFactors(params, u, w);
  if (params.drag) a -= f.k_d * u.norm() * u;   // 000 eq (6), drag term
  if (params.magnus) a += f.k_m * w.cross(u);   // 000 eq (6), Magnus term
  return a;
}

Eigen::Vector3d spinRate(const FlightParams& params, const Eigen::Vector3d& w) {
  return -params.spin_decay * w;
}

std::string validate(const FlightParams& p) {
  auto bad = [](const char* name, double value, bool positive) {
    if (!std::isfinite(value)) return std::string(name) + " is not a finite number";
    if (positive ? value <= 0.0 : value < 0.0)
      return std::string(name) + (positive ? " must be > 0" : " must be >= 0") + " (got " +
             std::to_string(value) + ")";
    return std::string();
  };
  const std::pair<const char*, double> positive[] = {
      {"flight.gravity", p.gravity}, {"flight.rho", p.rho}, {"ball.mass", p.ball.mass},
      {"ball.radius", p.ball.radius}};
  for (const auto& kv : positive) {
    std::string e = bad(kv.first, kv.second, true);
    if (!e.empty()) return e;
  }
  const std::pair<const char*, double> nonneg[] = {
      {"flight.k_d", p.k_d}, {"flight.k_m", p.k_m}, {"flight.spin_decay", p.spin_decay},
      {"flight.a_D", p.a_D}, {"flight.a_M", p.a_M}};
  for (const auto& kv : nonneg) {
    std::string e = bad(kv.first, kv.second, false);
    if (!e.empty()) return e;
  }
  if (!std::isfinite(p.b_D)) return "flight.b_D is not a finite number";
  if (!std::isfinite(p.b_M)) return "flight.b_M is not a finite number";
  if (!std::isfinite(p.c_DS)) return "flight.c_DS is not a finite number";
  if (p.c_DS < 0.0) return "flight.c_DS must be >= 0 (got " + std::to_string(p.c_DS) + ")";
  if (p.c_DS != 0.0 && p.aero != AeroKind::kSpinAxisDependent)
    return "flight.c_DS needs aero spin_axis_dependent (it adds to C_D, 002 eq 3)";
  if (p.a_D - std::abs(p.b_D) < 0.0) return "flight.b_D makes C_D negative (|b_D| > a_D)";
  if (!p.wind.allFinite()) return "flight.wind is not finite";
  return "";
}

}  // namespace physics
}  // namespace topspin
