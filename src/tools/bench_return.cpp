// `topspin bench return`: return planning speed (issue 21: <= 1 ms per prediction at p99) and
// accuracy on seeded random incoming balls and targets on the far half: Google Benchmark's
// mean time per plan, the per-plan wall-time distribution (p50 / p99 / max), the landing error
// of the planned command flown through the racket law and the real table, and the share of
// feasible returns.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>

#include "bench.h"
#include "topspin/physics/propagator.h"
#include "topspin/planning/return_planner.h"

namespace topspin {
namespace cli {
namespace {

struct Case {
  physics::BallState ball;
  planning::ReturnTarget target;
};

std::vector<Case> cases(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<Case> out;
  for (int i = 0; i < n; ++i) {
    Case c;
    c.ball.p = Eigen::Vector3d(-1.45 - 0.25 * U(rng), -0.5 + U(rng), 0.12 + 0.3 * U(rng));
    c.ball.v = Eigen::Vector3d(-3 - 4 * U(rng), -0.8 + 1.6 * U(rng), -1.0 + 2.5 * U(rng));
    c.ball.w = Eigen::Vector3d(-150 + 300 * U(rng), -150 + 300 * U(rng), -80 + 160 * U(rng));
    c.target.landing = Eigen::Vector2d(0.3 + 0.9 * U(rng), -0.6 + 1.2 * U(rng));
    out.push_back(c);
  }
  return out;
}

Eigen::Matrix<double, 9, 9> covariance() {
  Eigen::Matrix<double, 9, 1> sd;
  sd << 0.004, 0.004, 0.004, 0.05, 0.05, 0.05, 8, 8, 8;
  return sd.array().square().matrix().asDiagonal();
}

const physics::Model& model() {
  static const physics::Model m = physics::preset("topspin");
  return m;
}

void BM_PlanReturn(benchmark::State& st) {
  const planning::ReturnPlanner planner(model());
  const std::vector<Case> cs = cases(50, 1);
  size_t i = 0;
  for (auto _ : st) {
    const Case& c = cs[i++ % cs.size()];
    benchmark::DoNotOptimize(planner.plan(c.ball, covariance(), c.target).landing.x());
  }
}
BENCHMARK(BM_PlanReturn)->Name("return/plan")->Unit(benchmark::kMicrosecond);

/// CPU time of this thread [s] (the plan's own work, whatever else the machine runs).
double threadCpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

int run(const std::vector<std::string>& argv) {
  std::vector<std::string> gb;
  int n = 500, seed = 1;
  for (size_t i = 0; i < argv.size(); ++i) {
    if (argv[i] == "--help" || argv[i] == "-h") {
      std::printf("usage: topspin bench return [--shots N] [--seed S] [--benchmark_* flags]\n"
                  "Return planning: time per plan (Google Benchmark and p50/p99 over N plans),\n"
                  "landing error of the planned command and feasible share.\n");
      return 0;
    }
    if ((argv[i] == "--shots" || argv[i] == "--seed") && i + 1 < argv.size()) {
      char* end = nullptr;
      const long v = std::strtol(argv[i + 1].c_str(), &end, 10);
      if (*end != '\0' || v < 1 || v > 100000) throw UsageError(argv[i] + " takes a count in [1, 100000]");
      (argv[i] == "--shots" ? n : seed) = static_cast<int>(v);
      ++i;
      continue;
    }
    gb.push_back(argv[i]);
  }
  runGoogleBenchmarks("return/", gb);
  const planning::ReturnPlanner planner(model());
  std::vector<double> times, cpu, errors, flights, infeasible_flights;
  int feasible = 0;
  for (const Case& c : cases(n, seed)) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpu();
    const planning::ReturnPlan p = planner.plan(c.ball, covariance(), c.target);
    cpu.push_back(threadCpu() - c0);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    flights.push_back(p.flights);
    if (!p.feasible) {
      infeasible_flights.push_back(p.flights);
      continue;
    }
    ++feasible;
    const rebound::ReboundResult r =
        rebound::racketRebound(planner.config().racket, c.ball.v, c.ball.w, p.racket);
    physics::BallState out = c.ball;
    out.v = r.v;
    out.w = r.w;
    physics::FlyOptions opt;
    opt.dt = 0.002;
    opt.max_bounces = 1;
    opt.record = false;
    opt.hit_plane.enabled = false;
    const physics::FlightResult f = physics::Propagator(model()).fly(out, opt);
    if (!f.events.empty() && f.events.front().type == physics::EventType::kTableBounce)
      errors.push_back((f.events.front().before.p.head<2>() - c.target.landing).norm());
  }
  std::printf("\n%d plans (seed %d): feasible %d (%.1f %%), on the table %zu\n", n, seed, feasible,
              100.0 * feasible / n, errors.size());
  std::printf("plan wall time p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", quantile(times, 0.5) * 1e3,
              quantile(times, 0.99) * 1e3, quantile(times, 1.0) * 1e3);
  std::printf("plan CPU time  p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", quantile(cpu, 0.5) * 1e3,
              quantile(cpu, 0.99) * 1e3, quantile(cpu, 1.0) * 1e3);
  std::printf("return flights per plan p50 %.0f, p99 %.0f, max %.0f\n", quantile(flights, 0.5),
              quantile(flights, 0.99), quantile(flights, 1.0));
  if (!infeasible_flights.empty())
    std::printf("return flights of the %zu infeasible plans: median %.0f, max %.0f\n",
                infeasible_flights.size(), quantile(infeasible_flights, 0.5),
                quantile(infeasible_flights, 1.0));
  std::printf("landing error (command flown at dt 2 ms through the real table) median %.3f mm, "
              "p90 %.3f mm, max %.3f mm\n",
              quantile(errors, 0.5) * 1e3, quantile(errors, 0.9) * 1e3, quantile(errors, 1.0) * 1e3);
  return 0;
}

BenchRegistrar reg("return", "return planning: plan time p99, landing error, feasible share", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
