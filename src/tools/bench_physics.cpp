// `topspin bench physics`: the paper's Euler at 0.1 ms (000 eq 34-35) against RK4 with exact
// event location, on a 1 s prediction with one bounce; time ratio in one run and the
// position error of each at the hitting plane against RK4 at 1 µs.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>

#include "bench.h"
#include "topspin/physics/propagator.h"

namespace topspin {
namespace cli {
namespace {

using physics::BallState;

struct Scenario {
  physics::Propagator prop{physics::preset("topspin")};
  BallState s0;
  physics::FlyOptions opt;
  Scenario() {
    // A slow topspin lob from the opponent's side: about 1 s to the robot's end line.
    s0.p = Eigen::Vector3d(1.60, 0.20, 0.30);
    s0.v = Eigen::Vector3d(-4.40, -0.10, 2.40);
    s0.w = Eigen::Vector3d(10.0, -120.0, 40.0);
    opt.horizon = 1.5;
    opt.max_bounces = 2;
    opt.record = false;
    opt.hit_plane.value = -1.37;
  }
};

const Scenario& scenario() {
  static const Scenario s;
  return s;
}

physics::FlightResult flyRk4(double dt) {
  physics::FlyOptions o = scenario().opt;
  o.dt = dt;
  return scenario().prop.fly(scenario().s0, o);
}

physics::FlightResult flyEuler(double dt) {
  physics::FlyOptions o = scenario().opt;
  o.dt = dt;
  return scenario().prop.flyEuler(scenario().s0, o);
}

void BM_Euler(benchmark::State& st) {
  const double dt = st.range(0) * 1e-6;
  for (auto _ : st) benchmark::DoNotOptimize(flyEuler(dt).final_state.p.x());
}
void BM_Rk4Events(benchmark::State& st) {
  const double dt = st.range(0) * 1e-3;
  for (auto _ : st) benchmark::DoNotOptimize(flyRk4(dt).final_state.p.x());
}
BENCHMARK(BM_Euler)->Arg(100)->Name("physics/euler_paper_dt_us")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Rk4Events)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Arg(100)->Arg(200)
    ->Name("physics/rk4_events_dt_ms")->Unit(benchmark::kMicrosecond);

class Collect : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) ns[r.benchmark_name()] = r.GetAdjustedRealTime() *
        (r.time_unit == benchmark::kMicrosecond ? 1e3 : 1.0);
    ConsoleReporter::ReportRuns(runs);
  }
};

int run(const std::vector<std::string>& argv) {
  for (const auto& a : argv)
    if (a == "--help" || a == "-h") {
      std::printf("usage: topspin bench physics [--benchmark_* flags]\n"
                  "Euler at 0.1 ms (000) vs RK4 with events; prints the time ratio and the\n"
                  "hitting-plane error of each against RK4 at 1 us.\n");
      return 0;
    }
  Collect rep;
  runGoogleBenchmarks("physics/", argv, &rep);

  const physics::FlightResult ref = flyRk4(1e-6);
  if (!ref.hit() || !ref.firstBounce()) {
    std::fprintf(stderr, "reference flight did not bounce and reach the plane; events:\n");
    for (const auto& e : ref.events)
      std::fprintf(stderr, "  %s t=%.4f p=(%.3f %.3f %.3f)\n", physics::toString(e.type),
                   e.before.t, e.before.p.x(), e.before.p.y(), e.before.p.z());
    return 1;
  }
  const Eigen::Vector3d ref_hit = ref.hit()->before.p;
  std::printf("\nreference (RK4, dt 1 us): bounce at t=%.4f s (%.4f, %.4f), hit plane x=-1.37 at "
              "t=%.4f s, y=%.4f z=%.4f\n",
              ref.firstBounce()->before.t, ref.firstBounce()->before.p.x(),
              ref.firstBounce()->before.p.y(), ref.hit()->before.t, ref_hit.y(), ref_hit.z());
  const double euler_ns = rep.ns["physics/euler_paper_dt_us/100"];
  const physics::FlightResult eu = flyEuler(1e-4);
  std::printf("%-32s %12s %10s %16s\n", "method", "time [us]", "speed-up", "hit error [mm]");
  std::printf("%-32s %12.2f %10s %16.4f\n", "Euler 0.1 ms (000 eq 34-35)", euler_ns / 1e3, "1x",
              eu.hit() ? (eu.hit()->before.p - ref_hit).norm() * 1e3 : -1.0);
  for (int ms : {5, 10, 20, 50, 100, 200}) {
    const double t = rep.ns["physics/rk4_events_dt_ms/" + std::to_string(ms)];
    const physics::FlightResult r = flyRk4(ms * 1e-3);
    char name[64];
    std::snprintf(name, sizeof(name), "RK4 + events, dt %d ms", ms);
    std::printf("%-32s %12.2f %9.0fx %16.4f\n", name, t / 1e3, euler_ns / t,
                r.hit() ? (r.hit()->before.p - ref_hit).norm() * 1e3 : -1.0);
  }
  return 0;
}

BenchRegistrar reg("physics", "Euler (000) vs RK4 with events: time ratio and hit error", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
