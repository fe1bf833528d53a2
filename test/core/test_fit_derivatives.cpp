// The fits' automatic derivatives (audit/fit.h, issue 18): the Jacobian of the predicted
// positions through RK4 and a located bounce agrees with central differences of whole
// propagations, over the latent state and the shared coefficients (flight, table, rebound
// law); the fits reach the same optimum with either; where the differentiated pass cannot
// follow the Propagator (a floor stop) it says so and the cost falls back; by default only the
// blocks with central differences (tune's) are differentiated automatically.
#include <cmath>
#include <random>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "topspin/audit/extension.h"
#include "topspin/audit/fit.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"

using namespace topspin;

namespace {

/// One seeded flight toward -x with a bounce on the robot's half, 150 Hz, noise σ [m].
audit::FitData flight(const physics::Model& m, std::mt19937_64& rng, double sigma) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, sigma);
  physics::BallState s;
  s.p = Eigen::Vector3d(1.2, 0.2 * u(rng), 0.35 + 0.03 * u(rng));
  s.v = Eigen::Vector3d(-5.0 + 0.5 * u(rng), 0.3 * u(rng), 1.2 + 0.2 * u(rng));
  s.w = Eigen::Vector3d(30 * u(rng), 120 * u(rng), 40 * u(rng));
  audit::FitData d;
  d.id = "f";
  d.spin = s.w;
  std::vector<double> t;
  for (int k = 0; k < 75; ++k) t.push_back(k / 150.0);
  const auto st = physics::Propagator(m).statesAt(s, t, 0.002);
  for (size_t k = 0; k < st.size() && st[k].p.x() > -1.5; ++k) {
    d.t.push_back(t[k]);
    d.p.push_back(st[k].p + Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  return d;
}

audit::ModelSpec specWithEffects(bool spin_known) {
  audit::ModelSpec spec;
  spec.base = physics::preset("topspin");
  spec.base.table.net = false;
  spec.spin_known = spin_known;
  spec.latent_spin = !spin_known;
  spec.law = "sliding_rolling";
  spec.effects = {"drag", "wind", "gravity_bias", "table_offset"};
  if (spin_known) spec.effects.push_back("magnus");
  return spec;
}

/// Largest |automatic - central difference| over the Jacobian, relative to the column's scale.
double worstColumnError(const audit::ModelSpec& spec, const std::vector<double>& theta,
                        const audit::Latent& x, const audit::FitData& d) {
  std::vector<Eigen::Vector3d> pos;
  Eigen::MatrixXd J;
  EXPECT_TRUE(audit::predictPositionsJacobian(spec, theta.data(), x.data(), d, d.size(), true,
                                              &pos, &J));
  const int L = spec.latentDim(), K = spec.sharedDim();
  EXPECT_EQ(J.cols(), L + K);
  EXPECT_EQ(J.rows(), static_cast<long>(3 * d.size()));
  double worst = 0.0;
  for (int c = 0; c < L + K; ++c) {
    std::vector<double> th = theta;
    audit::Latent xp = x, xm = x;
    double* v = c < L ? &xp[static_cast<size_t>(c)] : &th[static_cast<size_t>(c - L)];
    const double h = 1e-6 * std::max(1.0, std::abs(*v));
    auto positions = [&](double delta) {
      audit::Latent xx = x;
      std::vector<double> tt = theta;
      (c < L ? xx[static_cast<size_t>(c)] : tt[static_cast<size_t>(c - L)]) += delta;
      return audit::predictPositions(spec, spec.model(tt.data()), xx.data(), d, d.size());
    };
    const auto a = positions(h), b = positions(-h);
    double scale = 1e-12, err = 0.0;
    for (size_t k = 0; k < d.size(); ++k)
      for (int i = 0; i < 3; ++i) {
        const double fd = (a[k][i] - b[k][i]) / (2.0 * h);
        scale = std::max(scale, std::abs(fd));
        err = std::max(err, std::abs(J(static_cast<long>(3 * k) + i, c) - fd));
      }
    worst = std::max(worst, err / scale);
    EXPECT_LT(err / scale, 1e-4) << "column " << c << " (" << (c < L ? "latent" : "theta") << ")";
  }
  return worst;
}

}  // namespace

TEST(FitDerivatives, AutomaticJacobianMatchesCentralDifferencesThroughTheBounce) {
  std::mt19937_64 rng(20261222);
  for (bool spin_known : {true, false}) {
    const audit::ModelSpec spec = specWithEffects(spin_known);
    std::vector<double> theta = spec.initialShared();
    // Away from the base: every coefficient moved, so no derivative is taken at a special point.
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < spec.sharedDim(); ++i) {
      double lo, hi;
      spec.bounds(i, &lo, &hi);
      theta[static_cast<size_t>(i)] =
          std::clamp(theta[static_cast<size_t>(i)] + 0.02 * u(rng) * (hi - lo), lo, hi);
    }
    const physics::Model truth = spec.model(theta.data());
    for (int f = 0; f < 3; ++f) {
      const audit::FitData d = flight(truth, rng, 0.0);
      ASSERT_GT(d.size(), 40u);
      audit::Latent x = audit::initialLatent(spec, d);
      if (!spin_known) {
        x[6] = d.spin.x();
        x[7] = d.spin.y();
        x[8] = d.spin.z();
      }
      const double worst = worstColumnError(spec, theta, x, d);
      RecordProperty("worst_relative_error", std::to_string(worst));
    }
  }
}

TEST(FitDerivatives, JointFitReachesTheSameOptimumEitherWay) {
  audit::ModelSpec spec = specWithEffects(true);
  spec.effects = {"drag", "magnus"};
  spec.derivatives = audit::Derivatives::kEverywhere;  // the audit's forward blocks too
  std::mt19937_64 rng(7);
  physics::Model truth = spec.base;
  truth.rebound.restitution -= 0.03;
  truth.flight.k_d *= 1.06;
  truth.flight.a_D *= 1.06;
  truth.flight.b_D *= 1.06;
  std::vector<audit::FitData> data;
  for (int i = 0; i < 4; ++i) data.push_back(flight(truth, rng, 0.002));
  std::vector<audit::Latent> start;
  for (const auto& d : data) start.push_back(audit::initialLatent(spec, d));
  std::vector<double> th_auto = spec.initialShared(), th_num = th_auto;
  std::vector<audit::Latent> x_auto = start, x_num = start;
  const std::vector<int> all = {0, 1, 2, 3};
  const double ssr_auto = audit::fitJoint(spec, data, all, &x_auto, &th_auto);
  audit::ModelSpec numeric = spec;
  numeric.derivatives = audit::Derivatives::kNumeric;
  const double ssr_num = audit::fitJoint(numeric, data, all, &x_num, &th_num);
  ASSERT_TRUE(std::isfinite(ssr_auto));
  EXPECT_NEAR(ssr_auto, ssr_num, 1e-6 * ssr_num);
  for (size_t i = 0; i < th_auto.size(); ++i)
    EXPECT_NEAR(th_auto[i], th_num[i], 1e-4) << spec.sharedNames()[i];
  // And the fit found the truth's restitution (0.03 below the base's) to within the noise.
  EXPECT_NEAR(th_auto[0], truth.rebound.restitution, 0.01);
}

TEST(FitDerivatives, AFloorStopIsNotDifferentiatedButFallsBack) {
  // Off the table's outline the ball falls to the floor, where the Propagator stops: the
  // differentiated pass (table contacts only) cannot follow and says so.
  audit::ModelSpec spec = specWithEffects(true);
  spec.derivatives = audit::Derivatives::kEverywhere;
  audit::FitData d;
  d.spin = Eigen::Vector3d(0, 50, 0);
  for (int k = 0; k < 100; ++k) {
    d.t.push_back(k / 100.0);
    d.p.push_back(Eigen::Vector3d::Zero());
  }
  const audit::Latent x = {3.0, 0.0, 0.5, 1.0, 0.0, 0.0};
  const std::vector<double> theta = spec.initialShared();
  std::vector<Eigen::Vector3d> pos;
  Eigen::MatrixXd J;
  EXPECT_FALSE(audit::predictPositionsJacobian(spec, theta.data(), x.data(), d, d.size(), true,
                                               &pos, &J));
  ASSERT_EQ(pos.size(), d.size());
  // The cost still has a Jacobian: finite differences, finite.
  std::unique_ptr<ceres::CostFunction> cost(
      audit::makeTrajectoryCost(spec, d, d.size(), nullptr));
  std::vector<double> res(3 * d.size()), jl(3 * d.size() * 6),
      jt(3 * d.size() * static_cast<size_t>(spec.sharedDim()));
  const double* params[2] = {x.data(), theta.data()};
  double* jac[2] = {jl.data(), jt.data()};
  ASSERT_TRUE(cost->Evaluate(params, res.data(), jac));
  for (double v : jl) ASSERT_TRUE(std::isfinite(v));
  EXPECT_NEAR(jl[0], 1.0, 1e-6);  // ∂p_x(t_0)/∂p_x0
}

TEST(FitDerivatives, ByDefaultOnlyTheCentralDifferenceBlocksAreAutomatic) {
  // Same point, three ways: the forward-difference block (audit) under kAutomatic equals the
  // one under kNumeric bit for bit; the central block (tune) under kAutomatic equals kEverywhere.
  std::mt19937_64 rng(3);
  audit::ModelSpec spec = specWithEffects(true);
  const audit::FitData d = flight(spec.base, rng, 0.002);
  const audit::Latent x = audit::initialLatent(spec, d);
  const std::vector<double> theta = spec.initialShared();
  auto jacobianOf = [&](audit::Derivatives how, bool central) {
    spec.derivatives = how;
    std::unique_ptr<ceres::CostFunction> cost(
        audit::makeTrajectoryCost(spec, d, d.size(), nullptr, 2.0, 1.0, central));
    std::vector<double> res(3 * d.size()), jl(3 * d.size() * 6),
        jt(3 * d.size() * static_cast<size_t>(spec.sharedDim()));
    const double* params[2] = {x.data(), theta.data()};
    double* jac[2] = {jl.data(), jt.data()};
    EXPECT_TRUE(cost->Evaluate(params, res.data(), jac));
    jl.insert(jl.end(), jt.begin(), jt.end());
    return jl;
  };
  EXPECT_EQ(jacobianOf(audit::Derivatives::kAutomatic, false),
            jacobianOf(audit::Derivatives::kNumeric, false));
  EXPECT_EQ(jacobianOf(audit::Derivatives::kAutomatic, true),
            jacobianOf(audit::Derivatives::kEverywhere, true));
  EXPECT_NE(jacobianOf(audit::Derivatives::kAutomatic, true),
            jacobianOf(audit::Derivatives::kNumeric, true));
}
