// The fits' residual block of one trajectory and its derivatives (fit.h): forward-mode
// automatic differentiation through the flight law's RK4 on the Propagator's steps, with the
// saltation at each table bounce; finite differences where that pass cannot follow the
// Propagator (net, floor, grazing contact) or where the spec asks for them.
#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>
#include <utility>

#include <ceres/ceres.h>
#include <ceres/jet.h>

#include "topspin/audit/fit.h"
#include "topspin/physics/event_locator.h"
#include "topspin/physics/flight_law.h"
#include "topspin/physics/propagator.h"
#include "topspin/physics/rebound_law.h"

namespace topspin {
namespace audit {

namespace {

using physics::FlightCoefficients;
using physics::Vec3;
using Coefficients = FlightCoefficients<double>;

/// The model at θ and what the map θ -> model does to the coefficients, the table height and
/// the rebound law: the models at θ ± h_i e_i (central differences of closed forms).
struct ModelMap {
  physics::Model m;
  Coefficients c;
  bool spin_drag = false;  ///< the c_DS term is needed at θ or at a neighbour
  std::vector<physics::Model> plus, minus;
  std::vector<Coefficients> c_plus, c_minus;
  std::vector<double> two_h;  ///< 2 h_i
};

ModelMap modelMap(const ModelSpec& spec, const double* theta, bool with_theta) {
  ModelMap mm;
  mm.m = spec.model(theta);
  mm.c = physics::flightCoefficients(mm.m.flight);
  mm.spin_drag = mm.c.spin_drag;
  if (!with_theta) return mm;
  const int k = spec.sharedDim();
  std::vector<double> th(theta, theta + k);
  for (int i = 0; i < k; ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(theta[i]));
    th[static_cast<size_t>(i)] = theta[i] + h;
    mm.plus.push_back(spec.model(th.data()));
    th[static_cast<size_t>(i)] = theta[i] - h;
    mm.minus.push_back(spec.model(th.data()));
    th[static_cast<size_t>(i)] = theta[i];
    mm.c_plus.push_back(physics::flightCoefficients(mm.plus.back().flight));
    mm.c_minus.push_back(physics::flightCoefficients(mm.minus.back().flight));
    mm.spin_drag = mm.spin_drag || mm.c_plus.back().spin_drag || mm.c_minus.back().spin_drag;
    mm.two_h.push_back(2.0 * h);
  }
  return mm;
}

/// The coefficients at θ as Jets whose derivative entries offset + i are ∂/∂θ_i.
template <typename J>
FlightCoefficients<J> jetCoefficients(const ModelMap& mm, int offset) {
  FlightCoefficients<J> c = mm.c.template cast<J>();
  c.spin_drag = mm.spin_drag;
  auto seed = [&](J* f, auto get) {
    for (size_t i = 0; i < mm.two_h.size(); ++i)
      f->v[offset + static_cast<int>(i)] = (get(mm.c_plus[i]) - get(mm.c_minus[i])) / mm.two_h[i];
  };
  seed(&c.gravity, [](const Coefficients& x) { return x.gravity; });
  seed(&c.k_d, [](const Coefficients& x) { return x.k_d; });
  seed(&c.k_m, [](const Coefficients& x) { return x.k_m; });
  seed(&c.drag_scale, [](const Coefficients& x) { return x.drag_scale; });
  seed(&c.lift_scale, [](const Coefficients& x) { return x.lift_scale; });
  seed(&c.a_D, [](const Coefficients& x) { return x.a_D; });
  seed(&c.b_D, [](const Coefficients& x) { return x.b_D; });
  seed(&c.a_M, [](const Coefficients& x) { return x.a_M; });
  seed(&c.b_M, [](const Coefficients& x) { return x.b_M; });
  seed(&c.c_DS, [](const Coefficients& x) { return x.c_DS; });
  seed(&c.radius, [](const Coefficients& x) { return x.radius; });
  seed(&c.spin_decay, [](const Coefficients& x) { return x.spin_decay; });
  for (int a = 0; a < 3; ++a) seed(&c.wind[a], [a](const Coefficients& x) { return x.wind[a]; });
  return c;
}

template <typename J>
Eigen::Vector3d value(const Vec3<J>& x) {
  return Eigen::Vector3d(x[0].a, x[1].a, x[2].a);
}

struct Point3 {
  Eigen::Vector3d p, v, w;
};

/// Whether the step of size h from (p, v, w) meets the table as physics::Propagator::advance
/// decides it (Hermite bracket, Newton on the step, on the table's outline while descending);
/// *tau: the contact time after the step's start [s].
bool tableContact(const physics::Model& m, const Coefficients& c, const Point3& s,
                  const Point3& n, double h, double* tau) {
  const double r = m.flight.ball.radius;
  const physics::EventSurface g{Eigen::Vector3d::UnitZ(), m.table.surface_z + r};
  const physics::EventPoint e0{s.p, s.v}, e1{n.p, n.v};
  double lo, hi;
  if (!physics::hermiteBracket(g, e0, e1, h, &lo, &hi)) return false;
  const double a = 0.5 * (lo + hi) / h;
  const Eigen::Vector3d pm = (1.0 - a) * s.p + a * n.p;
  const double margin = 0.05 + (n.p - s.p).norm();
  if (std::abs(pm.x()) > m.table.halfLength() + margin ||
      std::abs(pm.y()) > m.table.halfWidth() + margin)
    return false;
  const physics::LocatedEvent<Point3> ev = physics::newtonEvent<Point3>(
      g, physics::hermiteRoot(g, e0, e1, h, lo, hi), h, physics::FlyOptions().event_tol,
      [&](double t) {
        Point3 x = s;
        physics::rk4Step<double, double>(c, &x.p, &x.v, &x.w, t);
        return x;
      },
      [](const Point3& x) { return physics::EventPoint{x.p, x.v}; });
  Point3 at = ev.state;
  if (ev.converged) {
    at.p -= ev.step * at.v;
    at.v -= ev.step * physics::acceleration<double, double>(c, at.v, at.w);
  } else if (std::abs(ev.g) > 1e-9) {
    return false;  // grazing: no clean crossing (the Propagator's rule)
  }
  if (!(m.table.onSurface(at.p.x(), at.p.y()) && at.v.z() < 0.0)) return false;
  *tau = ev.tau;
  return true;
}

/// The Jet state at a located contact (flown there at the nominal contact time) replaced by
/// the emergent state at that nominal time: the contact time's own derivative
/// dτ = -(∂g)/(v_z) (g = p_z - surface - r), the rebound law's Jacobian (central differences)
/// and, with θ, its derivative over θ (entries offset + i); then f⁺ dτ taken back (saltation).
template <typename J>
void bounce(const ModelMap& mm, const J& surface, int offset, bool with_theta, Vec3<J>* p,
            Vec3<J>* v, Vec3<J>* w) {
  const Coefficients& c = mm.c;
  const double r = mm.m.flight.ball.radius;
  const Eigen::Vector3d v0 = value(*v), w0 = value(*w);
  const auto dtau = (-((*p)[2] - surface).v / v0.z()).eval();
  const Eigen::Vector3d a0 = physics::acceleration<double, double>(c, v0, w0);
  const Eigen::Vector3d s0 = physics::spinRate<double, double>(c, w0);
  for (int i = 0; i < 3; ++i) {
    (*p)[i].v += v0[i] * dtau;
    (*v)[i].v += a0[i] * dtau;
    (*w)[i].v += s0[i] * dtau;
  }
  auto reset = [&](const physics::Model& m, const Eigen::Vector3d& vi, const Eigen::Vector3d& wi) {
    const rebound::ReboundResult rr = rebound::applyRebound(m.rebound, vi, wi);
    Eigen::Matrix<double, 6, 1> y;
    y << rr.v, rr.w;
    return y;
  };
  const Eigen::Matrix<double, 6, 1> out = reset(mm.m, v0, w0);
  Eigen::Matrix<double, 6, 6> Jr;
  for (int k = 0; k < 6; ++k) {
    const double x0 = k < 3 ? v0[k] : w0[k - 3];
    const double step = 1e-6 * std::max(1.0, std::abs(x0));
    Eigen::Vector3d va = v0, vb = v0, wa = w0, wb = w0;
    if (k < 3) {
      va[k] += step;
      vb[k] -= step;
    } else {
      wa[k - 3] += step;
      wb[k - 3] -= step;
    }
    Jr.col(k) = (reset(mm.m, va, wa) - reset(mm.m, vb, wb)) / (2.0 * step);
  }
  Vec3<J> vp, wp;
  for (int i = 0; i < 3; ++i) {
    vp[i] = J(out[i]);
    wp[i] = J(out[3 + i]);
    for (int k = 0; k < 3; ++k) {
      vp[i].v += Jr(i, k) * (*v)[k].v + Jr(i, 3 + k) * (*w)[k].v;
      wp[i].v += Jr(3 + i, k) * (*v)[k].v + Jr(3 + i, 3 + k) * (*w)[k].v;
    }
  }
  if (with_theta) {
    for (size_t t = 0; t < mm.two_h.size(); ++t) {
      const Eigen::Matrix<double, 6, 1> dr =
          (reset(mm.plus[t], v0, w0) - reset(mm.minus[t], v0, w0)) / mm.two_h[t];
      for (int i = 0; i < 3; ++i) {
        vp[i].v[offset + static_cast<int>(t)] += dr[i];
        wp[i].v[offset + static_cast<int>(t)] += dr[3 + i];
      }
    }
  }
  (*p)[2] = surface + J(r);  // on the contact plane, as the Propagator puts it
  const Eigen::Vector3d v1 = out.head<3>(), w1 = out.tail<3>();
  const Eigen::Vector3d a1 = physics::acceleration<double, double>(c, v1, w1);
  const Eigen::Vector3d s1 = physics::spinRate<double, double>(c, w1);
  for (int i = 0; i < 3; ++i) {
    (*p)[i].v -= v1[i] * dtau;
    vp[i].v -= a1[i] * dtau;
    wp[i].v -= s1[i] * dtau;
  }
  *v = vp;
  *w = wp;
}

/// The differentiated pass with N = latentDim - 2 (+ sharedDim when kTheta) derivative
/// entries: p_z, v (and the latent spin), then θ. The flight law, the contact time and the
/// rebound do not depend on p_x, p_y (the table plane is horizontal): their columns are the
/// unit columns, filled without derivative entries.
template <int N, bool kTheta>
bool jetPass(const ModelSpec& spec, const ModelMap& mm, const double* x, const FitData& d,
             size_t n, std::vector<Eigen::Vector3d>* values, Eigen::MatrixXd* jac) {
  using J = ceres::Jet<double, N>;
  using P = std::conditional_t<kTheta, J, double>;
  const int L = spec.latentDim(), E = L - 2 + (kTheta ? spec.sharedDim() : 0);
  if (N < E) return false;
  FlightCoefficients<P> c;
  J surface(mm.m.table.surface_z);
  if constexpr (kTheta) {
    c = jetCoefficients<J>(mm, L - 2);
    for (size_t i = 0; i < mm.two_h.size(); ++i)
      surface.v[L - 2 + static_cast<int>(i)] =
          (mm.plus[i].table.surface_z - mm.minus[i].table.surface_z) / mm.two_h[i];
  } else {
    c = mm.c;
  }
  Vec3<J> p, v, w;
  p[0] = J(x[0]);
  p[1] = J(x[1]);
  p[2] = J(x[2], 0);
  for (int i = 0; i < 3; ++i) {
    v[i] = J(x[3 + i], 1 + i);
    w[i] = J(spec.spin_known && !spec.latentSpin() ? d.spin[i] : 0.0);
    if constexpr (N >= 7) {
      if (spec.latentSpin()) w[i] = J(x[6 + i], 4 + i);
    }
  }
  double t = d.t[0];
  values->resize(n);
  jac->setZero(static_cast<long>(3 * n), E + 2);
  for (size_t k = 0; k < n; ++k) {
    const double target = d.t[k];
    const size_t bound = physics::stepBound(target - t, kFitStep, 64);
    for (size_t s = 0; t < target - 1e-12; ++s) {
      if (s >= bound) return false;
      const double h = std::min(kFitStep, target - t);
      Vec3<J> pn = p, vn = v, wn = w;
      physics::rk4Step<J, P>(c, &pn, &vn, &wn, h);
      double tau = 0.0;
      if (!tableContact(mm.m, mm.c, {value(p), value(v), value(w)},
                        {value(pn), value(vn), value(wn)}, h, &tau)) {
        p = pn, v = vn, w = wn;
        if (!(t + h > t)) return false;
        t += h;
        continue;
      }
      physics::rk4Step<J, P>(c, &p, &v, &w, tau);
      bounce<J>(mm, surface, L - 2, kTheta, &p, &v, &w);
      t += tau;
    }
    (*values)[k] = value(p);
    const long r = static_cast<long>(3 * k);
    (*jac)(r, 0) = 1.0;      // ∂p_x / ∂p_x0
    (*jac)(r + 1, 1) = 1.0;  // ∂p_y / ∂p_y0
    for (int i = 0; i < 3; ++i) jac->row(r + i).tail(E) = p[i].v.head(E).transpose();
  }
  return true;
}

/// The Jet sizes compiled: even (Eigen vectorises the derivative vectors two by two; an odd
/// block takes the next size, its last entry unused), p_z and v and up to 16 more.
using ThetaBlockSizes = std::integer_sequence<int, 6, 8, 10, 12, 14, 16, 18, 20>;
using LatentBlockSizes = std::integer_sequence<int, 4, 8>;

/// jetPass with the smallest compiled N >= the number of derivative entries `e` (a larger
/// block returns false: finite differences).
template <bool kTheta, int... Ns>
bool dispatch(int e, std::integer_sequence<int, Ns...>, const ModelSpec& spec, const ModelMap& mm,
              const double* x, const FitData& d, size_t n, std::vector<Eigen::Vector3d>* values,
              Eigen::MatrixXd* jac) {
  bool ok = false, found = false;
  ((e <= Ns && !found ? (found = true, ok = jetPass<Ns, kTheta>(spec, mm, x, d, n, values, jac))
                      : false),
   ...);
  return found && ok;
}

}  // namespace

bool predictPositionsJacobian(const ModelSpec& spec, const double* theta, const double* x,
                              const FitData& d, size_t n, bool with_theta,
                              std::vector<Eigen::Vector3d>* positions, Eigen::MatrixXd* jacobian) {
  const ModelMap mm = modelMap(spec, theta, with_theta);
  *positions = predictPositions(spec, mm.m, x, d, n, theta);
  // The jet pass starts from the measured spin as it is: a spin mapped by θ
  // (spin_measurement_frame, the scale alone) is left to the finite differences.
  if (spec.mapsSpin()) return false;
  if (n == 0) {
    jacobian->resize(0, spec.latentDim() + (with_theta ? spec.sharedDim() : 0));
    return true;
  }
  const int e = spec.latentDim() - 2 + (with_theta ? spec.sharedDim() : 0);
  std::vector<Eigen::Vector3d> values;
  const bool ok =
      with_theta
          ? dispatch<true>(e, ThetaBlockSizes{}, spec, mm, x, d, n, &values, jacobian)
          : dispatch<false>(e, LatentBlockSizes{}, spec, mm, x, d, n, &values, jacobian);
  if (!ok || !jacobian->allFinite()) return false;
  // The pass must have followed the Propagator's events (a net or floor stop, a contact it
  // judged otherwise, would leave its positions elsewhere).
  for (size_t k = 0; k < n; ++k)
    if (!((values[k] - (*positions)[k]).norm() <= 1e-6)) return false;
  return true;
}

namespace {

/// The block's residuals from the predicted positions (fit.h: makeTrajectoryCost).
bool residualsFrom(const std::vector<Eigen::Vector3d>& pred, const FitData& d, size_t n,
                   double power, double scale, double* res) {
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d e = pred[k] - d.p[k];
    if (!e.allFinite()) return false;
    if (power <= 2.0) {
      res[3 * k] = e.x();
      res[3 * k + 1] = e.y();
      res[3 * k + 2] = e.z();
    } else {
      res[k] = scale * std::pow(e.squaredNorm() / (scale * scale) + 1e-18, power / 4.0);
    }
  }
  return true;
}

/// The residuals as a function of the parameter blocks, for the finite differences.
struct ResidualFunctor {
  const ModelSpec* spec;
  const FitData* d;
  size_t n;
  const double* fixed_theta;
  double power, scale;
  bool operator()(double const* const* params, double* res) const {
    const double* th = fixed_theta ? fixed_theta : params[1];
    return residualsFrom(predictPositions(*spec, spec->model(th), params[0], *d, n, th), *d, n,
                         power, scale, res);
  }
};

class TrajectoryCost final : public ceres::CostFunction {
 public:
  TrajectoryCost(const ModelSpec& spec, const FitData& d, size_t n, const double* fixed_theta,
                 double power, double scale, bool central)
      : f_{&spec, &d, n, fixed_theta, power, scale}, central_(central) {
    const int rows = static_cast<int>(power <= 2.0 ? 3 * n : n);
    set_num_residuals(rows);
    mutable_parameter_block_sizes()->push_back(spec.latentDim());
    if (!fixed_theta) mutable_parameter_block_sizes()->push_back(spec.sharedDim());
    auto add = [&](auto* c) {
      c->AddParameterBlock(spec.latentDim());
      if (!fixed_theta) c->AddParameterBlock(spec.sharedDim());
      c->SetNumResiduals(rows);
      numeric_.reset(c);
    };
    if (central) {
      add(new ceres::DynamicNumericDiffCostFunction<ResidualFunctor, ceres::CENTRAL>(
          new ResidualFunctor(f_)));
    } else {
      add(new ceres::DynamicNumericDiffCostFunction<ResidualFunctor, ceres::FORWARD>(
          new ResidualFunctor(f_)));
    }
  }

  bool Evaluate(double const* const* params, double* res, double** jacobians) const override {
    if (!jacobians) return f_(params, res);
    const Derivatives how = f_.spec->derivatives;
    if (how == Derivatives::kNumeric || (how == Derivatives::kAutomatic && !central_))
      return numeric_->Evaluate(params, res, jacobians);
    const double* th = f_.fixed_theta ? f_.fixed_theta : params[1];
    std::vector<Eigen::Vector3d> pred;
    Eigen::MatrixXd J;
    if (!predictPositionsJacobian(*f_.spec, th, params[0], *f_.d, f_.n, !f_.fixed_theta, &pred,
                                  &J))
      return numeric_->Evaluate(params, res, jacobians);
    if (!residualsFrom(pred, *f_.d, f_.n, f_.power, f_.scale, res)) return false;
    const int L = f_.spec->latentDim();
    const int K = f_.fixed_theta ? 0 : f_.spec->sharedDim();
    // Rows of the residuals' Jacobian over all L + K columns.
    Eigen::MatrixXd R(num_residuals(), L + K);
    if (f_.power <= 2.0) {
      R = J;
    } else {
      const double s = f_.scale, q4 = f_.power / 4.0;
      for (size_t k = 0; k < f_.n; ++k) {
        const Eigen::Vector3d e = pred[k] - f_.d->p[k];
        const double q = e.squaredNorm() / (s * s) + 1e-18;
        // d/dθ of s q^(p/4) = s (p/4) q^(p/4 - 1) 2 eᵀ (dpred/dθ) / s²
        const double g = s * q4 * std::pow(q, q4 - 1.0) * 2.0 / (s * s);
        const long r = static_cast<long>(k);
        R.row(r) = g * (e.transpose() * J.middleRows<3>(3 * r));
      }
    }
    if (jacobians[0])
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], num_residuals(), L) = R.leftCols(L);
    if (K > 0 && jacobians[1])
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[1], num_residuals(), K) = R.rightCols(K);
    return true;
  }

 private:
  ResidualFunctor f_;
  bool central_;  ///< central differences where not automatic (else forward)
  std::unique_ptr<ceres::CostFunction> numeric_;
};

}  // namespace

ceres::CostFunction* makeTrajectoryCost(const ModelSpec& spec, const FitData& d, size_t n_use,
                                        const double* fixed_theta, double power, double scale,
                                        bool central) {
  return new TrajectoryCost(spec, d, n_use, fixed_theta, power, scale, central);
}

}  // namespace audit
}  // namespace topspin
