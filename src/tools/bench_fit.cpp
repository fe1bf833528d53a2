// `topspin bench fit`: one Jacobian of the fits' residual block (audit/fit.h:
// makeTrajectoryCost) on a simulated flight with one bounce, automatic (through the flight
// law's RK4 with the bounce's saltation) against the finite differences they replaced: the
// audit's latent-only block (forward differences) and tune's block with θ (central).
// docs/results/fit_derivatives.md.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <vector>

#include <ceres/ceres.h>

#include "bench.h"
#include "topspin/audit/fit.h"
#include "topspin/physics/propagator.h"

namespace topspin {
namespace cli {
namespace {

struct FitScenario {
  audit::ModelSpec spec;
  audit::FitData d;
  audit::Latent x;
  std::vector<double> theta;
  FitScenario() {
    spec.base = physics::preset("topspin");
    spec.base.table.net = false;
    spec.spin_known = true;
    spec.effects = {"drag", "magnus", "bounce_spin_friction"};  // tune's e, kd, km, mu
    physics::BallState s;
    s.p = Eigen::Vector3d(1.2, 0.1, 0.35);
    s.v = Eigen::Vector3d(-5.0, 0.2, 1.2);
    s.w = Eigen::Vector3d(20.0, -100.0, 30.0);
    std::vector<double> t;
    for (int k = 0; k < 70; ++k) t.push_back(k / 150.0);  // 0.46 s, the bounce at ~0.3 s
    for (const auto& st : physics::Propagator(spec.base).statesAt(s, t, 0.002)) {
      d.t.push_back(st.t);
      d.p.push_back(st.p);
    }
    d.spin = s.w;
    theta = spec.initialShared();
    x = audit::initialLatent(spec, d);
  }
};

const FitScenario& fitScenario() {
  static const FitScenario s;
  return s;
}

/// range(0): 1 automatic, 0 numeric; range(1): 1 with θ (tune, central), 0 latent only (audit).
void BM_FitJacobian(benchmark::State& st) {
  FitScenario sc = fitScenario();
  sc.spec.derivatives =
      st.range(0) ? audit::Derivatives::kEverywhere : audit::Derivatives::kNumeric;
  const bool with_theta = st.range(1) != 0;
  std::unique_ptr<ceres::CostFunction> cost(audit::makeTrajectoryCost(
      sc.spec, sc.d, sc.d.size(), with_theta ? nullptr : sc.theta.data(), 2.0, 1.0, with_theta));
  const size_t rows = 3 * sc.d.size();
  std::vector<double> res(rows), jl(rows * static_cast<size_t>(sc.spec.latentDim())),
      jt(rows * static_cast<size_t>(sc.spec.sharedDim()));
  const double* params[2] = {sc.x.data(), sc.theta.data()};
  double* jac[2] = {jl.data(), jt.data()};
  for (auto _ : st) {
    cost->Evaluate(params, res.data(), jac);
    benchmark::DoNotOptimize(jl[0]);
  }
}
BENCHMARK(BM_FitJacobian)
    ->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})
    ->Name("fit/jacobian_auto_theta")->Unit(benchmark::kMicrosecond);

int run(const std::vector<std::string>& argv) {
  for (const auto& a : argv)
    if (a == "--help" || a == "-h") {
      std::printf("usage: topspin bench fit [--benchmark_* flags]\n"
                  "One Jacobian of the fits' residual block on a flight with a bounce: automatic\n"
                  "(1) vs finite differences (0), latent only (0, the audit's forward\n"
                  "differences) or with the shared parameters (1, tune's central ones).\n");
      return 0;
    }
  return runGoogleBenchmarks("fit/", argv);
}

BenchRegistrar reg("fit", "the fits' Jacobian: automatic vs finite differences", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
