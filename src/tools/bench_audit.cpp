// `topspin bench audit`: hidden-effect harness. Each draw hides one effect of the vocabulary
// (random size within the ranges below) in simulated data, runs the audit and records the
// first finding; prints the confusion matrix, the correct-name rate and the null-data result.
#include <chrono>
#include <cstdio>
#include <map>
#include <random>

#include "bench.h"
#include "topspin/audit/audit.h"
#include "topspin/audit/hidden_effect.h"
#include "topspin/sim/effects.h"

namespace topspin {
namespace cli {
namespace {

const char* kUsage =
    "usage: topspin bench audit [--draws N] [--null-draws N] [--shots N] [--seed S]\n"
    "Hides one random effect (random size) per draw in simulated shots (150 Hz, 2 mm noise),\n"
    "runs the audit, prints the confusion matrix (true effect x first finding), the rate of\n"
    "correct names, findings on null data and the time per audit.\n\n"
    "  --draws N        hidden-effect draws (default 108: 12 per effect)\n"
    "  --null-draws N   draws with no effect (default 10)\n"
    "  --shots N        shots per draw (default 24)\n"
    "  --seed S         first seed (default 1000)\n"
    "  --threads N      audit threads (default 2)\n";

/// Sizes a real setup shows (magnitude range, random sign where both make sense).
struct Range {
  double lo, hi;
  bool signed_;
};
const std::map<std::string, Range>& ranges() {
  static const std::map<std::string, Range> r = {
      {"drag", {0.08, 0.30, true}},               // k_d off by 8-30 %
      {"magnus", {0.15, 0.40, true}},             // k_m off by 15-40 %
      {"spin_dependent_coefficients", {0.6, 1.6, false}},  // 0.6-1.6 x 002's b_D, b_M
      {"spin_decay", {0.3, 1.5, false}},          // λ [1/s]
      {"wind", {0.4, 2.0, false}},                // [m/s], random horizontal direction
      {"gravity_bias", {0.15, 0.40, true}},       // [m/s^2] (a 1.5-4 % scale error)
      {"table_offset", {0.005, 0.020, true}},     // [m]
      {"bounce_spin_friction", {0.08, 0.22, true}},  // μ = 0.25 ± this
      {"restitution_speed_dependence", {0.02, 0.06, true}},  // [s/m]
  };
  return r;
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  const int draws = a.integer("draws", 108, 0, 100000);
  const int null_draws = a.integer("null-draws", 10, 0, 100000);
  const int shots = a.integer("shots", 24, 6, 1000);
  const int seed = a.integer("seed", 1000, 0, 2000000000);
  const int threads = a.integer("threads", 2, 1, 64);
  a.finish();
  const auto& names = sim::effectNames();
  std::map<std::string, std::map<std::string, int>> confusion;
  int correct = 0, null_findings = 0, null_none = 0;
  double seconds = 0.0;
  int audits = 0;
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int total = draws + null_draws;
  for (int k = 0; k < total; ++k) {
    const bool null = k >= draws;
    const std::string effect = null ? "none" : names[static_cast<size_t>(k) % names.size()];
    physics::Model truth = audit::experimentBase();
    double size = 0.0;
    if (!null) {
      const Range& r = ranges().at(effect);
      size = r.lo + (r.hi - r.lo) * U(rng);
      if (r.signed_ && U(rng) < 0.5) size = -size;
      const double th = 6.283185307179586 * U(rng);
      if (effect == "bounce_spin_friction") {
        sim::applyEffect(&truth, effect, truth.rebound.friction + size);
      } else {
        sim::applyEffect(&truth, effect, size, Eigen::Vector3d(std::cos(th), std::sin(th), 0));
      }
    }
    audit::ExperimentConfig cfg;
    cfg.shots = shots;
    cfg.seed = static_cast<std::uint64_t>(seed) + static_cast<std::uint64_t>(k) + 1;
    const auto data = audit::simulateExperiment(truth, cfg);
    audit::AuditOptions opt;
    opt.threads = threads;
    const audit::AuditReport rep = audit::runAudit(data, audit::experimentBase(), opt);
    seconds += rep.seconds;
    ++audits;
    const std::string first = rep.findings.empty() ? "none" : rep.findings[0].effect;
    ++confusion[effect][first];
    if (null) {
      null_findings += static_cast<int>(rep.findings.size());
      null_none += rep.verdict == "none";
    } else if (first == effect) {
      ++correct;
    }
    std::printf("draw %3d/%d: hidden %-29s size %+8.4f -> first finding %-29s verdict %-11s "
                "RMSE %.2f -> %.2f mm (%.1f s)\n",
                k + 1, total, effect.c_str(), size, first.c_str(), rep.verdict.c_str(),
                rep.base_rmse_m * 1e3, rep.final_rmse_m * 1e3, rep.seconds);
    std::fflush(stdout);
  }
  std::vector<std::string> cols = names;
  cols.push_back("none");
  std::printf("\nconfusion matrix (rows: hidden effect, columns: first finding)\n%-29s", "");
  for (size_t j = 0; j < cols.size(); ++j) std::printf(" %4zu", j + 1);
  std::printf("\n");
  for (size_t i = 0; i < cols.size(); ++i) {
    if (!confusion.count(cols[i])) continue;
    std::printf("%2zu %-26s", i + 1, cols[i].c_str());
    for (const auto& c : cols) std::printf(" %4d", confusion[cols[i]][c]);
    std::printf("\n");
  }
  std::printf("\ncorrect names: %d / %d = %.1f %%\n", correct, draws,
              draws ? 100.0 * correct / draws : 0.0);
  std::printf("null data: %d / %d verdict none, %d findings in total\n", null_none, null_draws,
              null_findings);
  std::printf("mean audit time: %.2f s for %d trajectories (%d threads)\n",
              audits ? seconds / audits : 0.0, shots, threads);
  return 0;
}

BenchRegistrar reg("audit", "hidden-effect harness of the model audit: confusion matrix", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
