// `topspin bench estimation`: Google Benchmark speed of the estimators per new frame, in one run
// so the ratios are meaningful: the EKF update, our Ceres fit (warm-started) + full prediction
// with covariance, Nakashima's Nelder-Mead (002) per frame, Chen's fit (000).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>

#include "bench.h"
#include "topspin/estimation/ekf.h"
#include "topspin/estimation/flight_dynamics.h"
#include "topspin/estimation/nakashima.h"
#include "topspin/estimation/polynomial_fit.h"
#include "topspin/estimation/predictor.h"
#include "topspin/estimation/trajectory_fit.h"
#include "topspin/physics/propagator.h"

namespace topspin {
namespace cli {
namespace {

using estimation::Observations;

/// A topspin shot toward the robot measured at 150 Hz with 2 mm noise (002's setting).
struct Flight {
  physics::Model model = physics::preset("topspin");
  Observations obs;
  Flight() {
    physics::BallState s0;
    s0.p = Eigen::Vector3d(1.13, 0.0, 0.8);
    s0.v = Eigen::Vector3d(-5.43, 0.0, 0.8);
    s0.w = Eigen::Vector3d(0.0, 150.0, 80.0);
    physics::Propagator prop(model);
    std::vector<double> times;
    for (int i = 0; i < 100; ++i) times.push_back(i / 150.0);
    const auto states = prop.statesAt(s0, times, 0.001);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, 0.002);
    for (size_t i = 0; i < times.size(); ++i) {
      obs.t.push_back(times[i]);
      obs.p.push_back(states[i].p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    }
  }
};

const Flight& flight() {
  static const Flight f;
  return f;
}

void BM_EkfUpdate(benchmark::State& st) {
  const Flight& f = flight();
  estimation::EkfConfig cfg;
  cfg.spin_as_state = st.range(0) != 0;
  estimation::BallEkf ekf(f.model, cfg);
  ekf.setSpin(Eigen::Vector3d(0, 150, 80), Eigen::Matrix3d::Zero());
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 4e-6;
  size_t k = 0;
  for (auto _ : st) {
    if (k == 60) {  // a new flight every 60 frames (reset + initialisation included)
      ekf.reset();
      k = 0;
    }
    benchmark::DoNotOptimize(ekf.addObservation(f.obs.t[k], f.obs.p[k], R));
    ++k;
  }
}
BENCHMARK(BM_EkfUpdate)->Arg(0)->Arg(1)->Name("estimation/ekf_update_spin_as_state")
    ->Unit(benchmark::kMicrosecond);

/// Our estimator on frame N (fitter warm from frame N-1) + the full prediction with covariance.
void BM_OursPerFrame(benchmark::State& st) {
  const Flight& f = flight();
  const size_t n = static_cast<size_t>(st.range(0));
  estimation::TrajectoryFitter warm(f.model);
  for (size_t k = 5; k < n; ++k) warm.fit(f.obs.head(k));
  const Observations obs = f.obs.head(n);
  estimation::PredictionRequest req;
  for (auto _ : st) {
    estimation::TrajectoryFitter fitter = warm;
    const auto e = fitter.fit(obs);
    const auto p = estimation::predict(f.model, e.state, e.cov, req);
    benchmark::DoNotOptimize(p.hit.p.x());
  }
}
BENCHMARK(BM_OursPerFrame)->Arg(20)->Arg(40)->Arg(60)->Name("estimation/ours_fit_predict_frame")
    ->Unit(benchmark::kMicrosecond);

/// Our estimator over a whole flight from a cold start, frames 5..60 (the cold first frames and
/// every warm frame whose one step did not settle included), + the full prediction per frame;
/// Arg: the second start from eq (32) on (1) or off (0). Reported per iteration (56 frames).
void BM_OursWholeFlight(benchmark::State& st) {
  const Flight& f = flight();
  estimation::TrajectoryFitConfig cfg;
  cfg.second_start = st.range(0) != 0;
  estimation::PredictionRequest req;
  std::vector<Observations> heads;
  for (size_t k = 5; k <= 60; ++k) heads.push_back(f.obs.head(k));
  for (auto _ : st) {
    estimation::TrajectoryFitter fitter(f.model, cfg);
    for (const Observations& obs : heads) {
      const auto e = fitter.fit(obs);
      const auto p = estimation::predict(f.model, e.state, e.cov, req);
      benchmark::DoNotOptimize(p.hit.p.x());
    }
  }
}
BENCHMARK(BM_OursWholeFlight)->Arg(0)->Arg(1)->Name("estimation/ours_flight_56_frames")
    ->Unit(benchmark::kMicrosecond);

/// The prediction alone (arc, bounce, hit, linearised covariances).
void BM_Predict(benchmark::State& st) {
  const Flight& f = flight();
  const auto e = estimation::fitTrajectory(f.obs.head(40), f.model);
  estimation::PredictionRequest req;
  req.with_covariance = st.range(0) != 0;
  for (auto _ : st) {
    const auto p = estimation::predict(f.model, e.state, e.cov, req);
    benchmark::DoNotOptimize(p.hit.p.x());
  }
}
BENCHMARK(BM_Predict)->Arg(0)->Arg(1)->Name("estimation/predict_with_covariance")
    ->Unit(benchmark::kMicrosecond);

/// Nakashima's phase 2 on frame N: one Nelder-Mead run warm-started from frame N-1 (002).
void BM_NelderMeadPerFrame(benchmark::State& st) {
  const Flight& f = flight();
  const size_t n = static_cast<size_t>(st.range(0));
  estimation::NakashimaEstimator warm(f.model);
  for (size_t k = 0; k + 1 < n; ++k) warm.addObservation(f.obs.t[k], f.obs.p[k]);
  warm.forcePhase2();
  for (auto _ : st) {
    estimation::NakashimaEstimator est = warm;
    est.addObservation(f.obs.t[n - 1], f.obs.p[n - 1]);
    benchmark::DoNotOptimize(est.initialState().w.x());
  }
}
BENCHMARK(BM_NelderMeadPerFrame)->Arg(20)->Arg(40)->Arg(60)
    ->Name("estimation/nakashima_nelder_mead_frame")->Unit(benchmark::kMicrosecond);

/// One frame step of the flow with its 9x9 transition matrix (the fit's inner loop).
void BM_FlowStep(benchmark::State& st) {
  const Flight& f = flight();
  const estimation::DynamicsConstants c = estimation::dynamicsConstants(f.model.flight);
  estimation::State9 x;
  x << 1.13, 0.0, 0.8, -5.43, 0.0, 0.8, 0.0, 150.0, 80.0;
  estimation::Matrix9 F;
  for (auto _ : st) {
    benchmark::DoNotOptimize(
        estimation::flowWithBounces(f.model, c, x, 1.0 / 150.0, 0.01, &F)[0]);
  }
}
BENCHMARK(BM_FlowStep)->Name("estimation/flow_stm_one_frame")->Unit(benchmark::kMicrosecond);

void BM_ChenPerFrame(benchmark::State& st) {
  const Flight& f = flight();
  const Observations obs = f.obs.head(25);
  for (auto _ : st) benchmark::DoNotOptimize(estimation::chenEstimate(obs, f.model).state.w.x());
}
BENCHMARK(BM_ChenPerFrame)->Name("estimation/chen_25_points")->Unit(benchmark::kMicrosecond);

class Collect : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> us;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      const double t = r.GetAdjustedCPUTime();  // CPU time: the build machine is shared
      us[r.benchmark_name()] = r.time_unit == benchmark::kMicrosecond ? t : t / 1e3;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

int run(const std::vector<std::string>& argv) {
  for (const auto& a : argv)
    if (a == "--help" || a == "-h") {
      std::printf("usage: topspin bench estimation [--benchmark_* flags]\n"
                  "Per-frame speed of the EKF update, our fit + prediction, Nakashima's\n"
                  "Nelder-Mead (002) and Chen's fit (000), in one run, with the ratios.\n");
      return 0;
    }
  Collect rep;
  runGoogleBenchmarks("estimation/", argv, &rep);
  auto get = [&](const std::string& k) {
    for (const auto& kv : rep.us)
      if (kv.first.rfind(k, 0) == 0) return kv.second;
    return -1.0;
  };
  {
    const Flight& f = flight();
    estimation::TrajectoryFitter warm(f.model);
    for (size_t k = 5; k < 40; ++k) warm.fit(f.obs.head(k));
    const auto e = warm.fit(f.obs.head(40));
    std::printf("\nour warm-started fit at frame 40: %d LM iterations\n", e.iterations);
  }
  std::printf("\nsummary (one run, one core; CPU time per call; targets from issue 3):\n");
  std::printf("  EKF update, spin input     %8.2f us   (target <= 5 us; 001 anchor < 5 ms)\n",
              get("estimation/ekf_update_spin_as_state/0"));
  std::printf("  EKF update, spin as state  %8.2f us\n",
              get("estimation/ekf_update_spin_as_state/1"));
  for (int n : {20, 40, 60}) {
    const double ours = get("estimation/ours_fit_predict_frame/" + std::to_string(n));
    const double nm = get("estimation/nakashima_nelder_mead_frame/" + std::to_string(n));
    std::printf("  frame %2d: ours fit+prediction %8.1f us, Nelder-Mead (002) %8.1f us, ratio "
                "%5.1fx (target <= 100 us; 002 must fit in 6.7 ms)\n",
                n, ours, nm, nm / ours);
  }
  for (int on : {0, 1})
    std::printf("  whole flight, frames 5-60 from a cold start, second start %s: %6.1f us per frame "
                "(mean)\n",
                on ? "on " : "off", get("estimation/ours_flight_56_frames/" + std::to_string(on)) / 56.0);
  return 0;
}

BenchRegistrar reg("estimation", "per-frame speed: EKF, our fit + prediction, Nelder-Mead (002)",
                   run);

}  // namespace
}  // namespace cli
}  // namespace topspin
