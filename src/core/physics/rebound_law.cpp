#include "topspin/physics/rebound_law.h"

#include <cmath>
#include <limits>

namespace topspin {
namespace rebound {

Eigen::Vector3d contactVelocity(const Eigen::Vector3d& v, const Eigen::Vector3d& w, double r) {
  // 000 eq (18)-(19): v_bx = v_x - ω_y r, v_by = v_y + ω_x r
  return Eigen::Vector3d(v.x() - w.y() * r, v.y() + w.x() * r, v.z());
}

namespace {

double restitutionAt(const ReboundParams& p, double vz_in) {
  return p.restitution + p.restitution_slope * (std::abs(vz_in) - 3.0);
}

double slidingRatioImpl(const ReboundParams& p, double e, const Eigen::Vector3d& v,
                        const Eigen::Vector3d& w) {
  const Eigen::Vector3d vb = contactVelocity(v, w, p.radius);
  const double vb_xy = std::hypot(vb.x(), vb.y());
  if (vb_xy <= 1e-12) return std::numeric_limits<double>::infinity();
  return p.friction * (1.0 + e) * std::abs(v.z()) / vb_xy;  // 000 eq (25) left side
}

/// Chen 2010 friction model, equations (22)-(28), written term by term as in the paper.
ReboundResult chenFriction(const ReboundParams& p, const Eigen::Vector3d& vi,
                           const Eigen::Vector3d& wi) {
  const double r = p.radius;
  const double kv = restitutionAt(p, vi.z());
  const double ratio = slidingRatioImpl(p, kv, vi, wi);
  ReboundResult out;
  if (ratio <= 0.4) {
    // Sliding throughout: eq (22)-(23)
    const double den = std::hypot(vi.x() - wi.y() * r, vi.y() + wi.x() * r);
    const double s = p.friction * (1.0 + kv) * std::abs(vi.z()) / den;
    out.v.x() = s * (wi.y() * r - vi.x()) + vi.x();
    out.v.y() = s * (-wi.x() * r - vi.y()) + vi.y();
    out.v.z() = -kv * vi.z();                                   // eq (13)
    out.w.x() = wi.x() + 1.5 * s * (-wi.x() * r - vi.y()) / r;  // eq (23)
    out.w.y() = wi.y() - 1.5 * s * (wi.y() * r - vi.x()) / r;
    out.w.z() = wi.z();                                         // eq (14)
  } else {
    // Rolling at separation: eq (26)-(27)
    out.rolling = true;
    out.v.x() = 0.4 * wi.y() * r + 0.6 * vi.x();
    out.v.y() = -0.4 * wi.x() * r + 0.6 * vi.y();
    out.v.z() = -kv * vi.z();
    out.w.x() = 0.4 * wi.x() - 0.6 * vi.y() / r;
    out.w.y() = 0.4 * wi.y() + 0.6 * vi.x() / r;
    out.w.z() = wi.z();
  }
  return out;
}

/// Impulse form of the same physics with a general moment of inertia I = κ m r^2: the
/// tangential impulse J_t = -min(μ (1+e) |v_z|, |v_b| / (1 + 1/κ)) û_b (per unit mass).
ReboundResult slidingRolling(const ReboundParams& p, const Eigen::Vector3d& vi,
                             const Eigen::Vector3d& wi) {
  const double r = p.radius;
  const double kappa = p.inertia_factor;
  const double e = restitutionAt(p, vi.z());
  const Eigen::Vector3d vb = contactVelocity(vi, wi, r);
  const Eigen::Vector2d vb_xy(vb.x(), vb.y());
  const double speed = vb_xy.norm();
  const double stick = speed / (1.0 + 1.0 / kappa);  // impulse that brings v_b to rest
  const double slide = p.friction * (1.0 + e) * std::abs(vi.z());
  ReboundResult out;
  out.rolling = slide >= stick;
  const double j = out.rolling ? stick : slide;
  const Eigen::Vector2d jt = speed > 1e-12 ? Eigen::Vector2d(-j * vb_xy / speed)
                                           : Eigen::Vector2d::Zero();
  out.v = Eigen::Vector3d(vi.x() + jt.x(), vi.y() + jt.y(), -e * vi.z());
  // Torque of the impulse at the contact point (-r ẑ): Δω = (-r ẑ) × J / (κ r^2)
  const Eigen::Vector3d dw = Eigen::Vector3d(0, 0, -r).cross(Eigen::Vector3d(jt.x(), jt.y(), 0)) /
                             (kappa * r * r);
  out.w = wi + dw;
  return out;
}

ReboundResult zhangLinear(const ReboundParams& p, const Eigen::Vector3d& vi,
                          const Eigen::Vector3d& wi) {
  // 001 eq (20)
  ReboundResult out;
  out.v.x() = p.b1.dot(Eigen::Vector2d(vi.x(), wi.y()));
  out.v.y() = p.b2.dot(Eigen::Vector2d(vi.y(), wi.x()));
  out.v.z() = vi.z() * p.b3;
  out.w.x() = p.b4.dot(Eigen::Vector2d(vi.y(), wi.x()));
  out.w.y() = p.b5.dot(Eigen::Vector2d(vi.x(), wi.y()));
  out.w.z() = wi.z() * p.b6;
  return out;
}

ReboundResult chenLinear(const ReboundParams& p, const Eigen::Vector3d& vi,
                         const Eigen::Vector3d& wi) {
  // 000 eq (36)-(37)
  ReboundResult out;
  out.v = Eigen::Vector3d(p.kx * vi.x() + p.cx, p.ky * vi.y() + p.cy, p.kz * vi.z() + p.cz);
  out.w = wi;
  return out;
}

}  // namespace

double slidingRatio(const ReboundParams& p, const Eigen::Vector3d& v_in,
                    const Eigen::Vector3d& w_in) {
  return slidingRatioImpl(p, restitutionAt(p, v_in.z()), v_in, w_in);
}

ReboundResult applyRebound(const ReboundParams& p, const Eigen::Vector3d& v_in,
                           const Eigen::Vector3d& w_in) {
  switch (p.kind) {
    case ReboundKind::kChenFriction:
      return chenFriction(p, v_in, w_in);
    case ReboundKind::kSlidingRolling:
      return slidingRolling(p, v_in, w_in);
    case ReboundKind::kZhangLinear:
      return zhangLinear(p, v_in, w_in);
    case ReboundKind::kChenLinear:
      return chenLinear(p, v_in, w_in);
  }
  return chenFriction(p, v_in, w_in);
}

std::string validate(const ReboundParams& p) {
  auto finite = [](double x) { return std::isfinite(x); };
  if (!finite(p.radius) || p.radius <= 0) return "rebound.radius must be a finite number > 0";
  if (!finite(p.restitution) || p.restitution < 0 || p.restitution > 1.2)
    return "rebound.restitution must be in [0, 1.2]";
  if (!finite(p.restitution_slope)) return "rebound.restitution_slope is not finite";
  if (!finite(p.friction) || p.friction < 0) return "rebound.friction must be >= 0";
  if (!finite(p.inertia_factor) || p.inertia_factor <= 0)
    return "rebound.inertia_factor must be > 0";
  if (!p.b1.allFinite() || !p.b2.allFinite() || !finite(p.b3) || !p.b4.allFinite() ||
      !p.b5.allFinite() || !finite(p.b6))
    return "rebound.b1..b6 must be finite";
  for (double x : {p.kx, p.cx, p.ky, p.cy, p.kz, p.cz})
    if (!finite(x)) return "rebound.kx..cz must be finite";
  return "";
}

const char* toString(ReboundKind kind) {
  switch (kind) {
    case ReboundKind::kChenFriction:
      return "chen_friction";
    case ReboundKind::kSlidingRolling:
      return "sliding_rolling";
    case ReboundKind::kZhangLinear:
      return "zhang_linear";
    case ReboundKind::kChenLinear:
      return "chen_linear";
  }
  return "?";
}

bool parseReboundKind(const std::string& s, ReboundKind* kind) {
  for (ReboundKind k : {ReboundKind::kChenFriction, ReboundKind::kSlidingRolling,
                        ReboundKind::kZhangLinear, ReboundKind::kChenLinear}) {
    if (s == toString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

}  // namespace rebound
}  // namespace topspin
