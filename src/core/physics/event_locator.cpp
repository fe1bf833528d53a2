#include "topspin/physics/event_locator.h"

namespace topspin {
namespace physics {

namespace {

/// The cubic Hermite interpolant of g on u = τ/h in [0, 1] (values g0, g1, scaled rates d0, d1).
double hermite(double g0, double d0, double g1, double d1, double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * g0 + (u3 - 2 * u2 + u) * d0 + (-2 * u3 + 3 * u2) * g1 +
         (u3 - u2) * d1;
}

}  // namespace

bool hermiteBracket(const EventSurface& f, const EventPoint& s0, const EventPoint& s1, double h,
                    double* lo, double* hi) {
  const double g0 = f.value(s0.p), g1 = f.value(s1.p);
  const double d0 = f.rate(s0.v) * h, d1 = f.rate(s1.v) * h;
  if (g0 <= 0.0) return false;  // already past: only crossings into g <= 0 count
  // Cheap bound: cubic(u) >= min(g0, g1) - 4/27 (|d0 - Δ| + |d1 - Δ|), Δ = g1 - g0, since the
  // Hermite cubic is the chord plus two basis terms each bounded by 4/27 on [0, 1].
  const double delta = g1 - g0;
  if (std::min(g0, g1) - 4.0 / 27.0 * (std::abs(d0 - delta) + std::abs(d1 - delta)) > 0.0)
    return false;
  constexpr int kSamples = 8;  // a cubic has at most 2 interior extrema: 8 samples bracket any dip
  double prev_u = 0.0;
  for (int i = 1; i <= kSamples; ++i) {
    const double u = static_cast<double>(i) / kSamples;
    if (hermite(g0, d0, g1, d1, u) <= 0.0) {
      *lo = prev_u * h;
      *hi = u * h;
      return true;
    }
    prev_u = u;
  }
  // A dip between samples: check the cubic's interior minima exactly.
  const double A = 3 * (2 * g0 + d0 - 2 * g1 + d1), B = 2 * (-3 * g0 - 2 * d0 + 3 * g1 - d1),
               C = d0;
  const double disc = B * B - 4 * A * C;
  if (std::abs(A) > 1e-300 && disc >= 0.0) {
    for (double sgn : {-1.0, 1.0}) {
      const double u = (-B + sgn * std::sqrt(disc)) / (2 * A);
      if (u > 0.0 && u < 1.0 && hermite(g0, d0, g1, d1, u) <= 0.0) {
        *lo = std::floor(u * kSamples) / kSamples * h;
        *hi = u * h;
        return true;
      }
    }
  }
  return false;
}

double hermiteRoot(const EventSurface& f, const EventPoint& s0, const EventPoint& s1, double h,
                   double lo, double hi) {
  const double g0 = f.value(s0.p), g1 = f.value(s1.p);
  const double d0 = f.rate(s0.v) * h, d1 = f.rate(s1.v) * h;
  double ulo = lo / h, uhi = hi / h;
  // 14 halvings leave < 1e-4 of the step; Newton on the true flow finishes the job.
  for (int it = 0; it < 14; ++it) {
    const double um = 0.5 * (ulo + uhi);
    (hermite(g0, d0, g1, d1, um) > 0.0 ? ulo : uhi) = um;
  }
  return 0.5 * (ulo + uhi) * h;
}

}  // namespace physics
}  // namespace topspin
