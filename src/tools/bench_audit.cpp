// `topspin bench audit`: the audit in seeded random worlds (issue 15). Each world draws its own
// base rebound law from the family, drag level, table height, spin range and spin columns, and
// one hidden effect (or none); the audit gets experimentBase() as its current model. Prints
// the confusion matrix (hidden effect x first name), the base-law matrix, spin effects named
// on spin-free data and the time per audit with the load average.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <thread>
#include <map>

#include "bench.h"
#include "topspin/audit/audit.h"
#include "topspin/audit/hidden_effect.h"

namespace topspin {
namespace cli {
namespace {

const char* kUsage =
    "usage: topspin bench audit [--worlds N] [--shots N] [--seed S] [--null-fraction F]\n"
    "Seeded random worlds (base law, drag 0.9-1.1, table +-3 cm, spin 0/150/300/500 rad/s,\n"
    "spin columns or not, one hidden effect of random size or none), 150 Hz, 2 mm noise; runs\n"
    "the audit on each and prints the confusion matrix (hidden effect x first name), the\n"
    "base-law matrix, spin effects on spin-free data and the time per audit.\n\n"
    "  --worlds N         worlds (default 40)\n"
    "  --shots N          trajectories per world (default 20)\n"
    "  --seed S           first world seed (default 1000)\n"
    "  --null-fraction F  share of worlds without a hidden effect (default 0.2)\n"
    "  --hidden NAME      every world hides NAME (\"none\": none)\n"
    "  --law NAME         every world has base law NAME\n"
    "  --spin-columns N   1: every world writes its measured spin, 0: none (default random)\n"
    "  --threads N        audit threads (default 2)\n"
    "  --pairs N          the audit's pair step over its best N candidates (default 4, 0 off)\n"
    "  --verbose          the audit's progress lines on stderr\n";

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  const int worlds = a.integer("worlds", 40, 1, 100000);
  const int shots = a.integer("shots", 20, 6, 1000);
  const int seed = a.integer("seed", 1000, 0, 2000000000);
  const double null_fraction = a.num("null-fraction", 0.2, 0.0, 1.0);
  const std::string hidden = a.str("hidden");
  const std::string law = a.str("law");
  const int spin_columns = a.integer("spin-columns", -1, -1, 1);
  const int threads = a.integer("threads", 2, 1, 64);
  const int pairs = a.integer("pairs", audit::AuditOptions{}.pair_candidates, 0, 8);
  const bool verbose = a.flag("verbose");
  a.finish();
  std::map<std::string, std::map<std::string, int>> confusion, laws;
  int hidden_n = 0, correct = 0, null_n = 0, null_ok = 0, spin_free = 0, spin_free_bad = 0;
  double seconds = 0.0, load_sum = 0.0, cpu_sum = 0.0;
  for (int k = 0; k < worlds; ++k) {
    audit::WorldOptions wo;
    wo.none_fraction = null_fraction;
    wo.hidden = hidden;
    wo.law = law;
    wo.spin_columns = spin_columns;
    const audit::World w = audit::randomWorld(static_cast<std::uint64_t>(seed + k), wo);
    const auto data = audit::simulateWorld(w, shots);
    audit::AuditOptions opt;
    opt.threads = threads;
    opt.pair_candidates = pairs;
    if (verbose) opt.progress = [](const std::string& l) { std::fprintf(stderr, "[audit] %s\n", l.c_str()); };
    const std::clock_t cpu0 = std::clock();
    opt.spin_noise = w.spin_columns ? w.spin_noise : opt.spin_noise;
    const audit::AuditReport rep = audit::runAudit(data, audit::experimentBase(), opt);
    if (verbose) {
      for (const auto& s : rep.law_candidates)
        std::fprintf(stderr, "  %s: %.2f mm p %.3g score %.1f%s\n", s.effect.c_str(), s.rmse_m * 1e3,
                     s.p_value, s.score, s.significant ? " *" : "");
      for (size_t r = 0; r < rep.rounds.size(); ++r)
        for (const auto& s : rep.rounds[r])
          std::fprintf(stderr, "  round %zu %s: %.2f mm p %.3g score %.1f improved %d%s\n", r + 1,
                       s.effect.c_str(), s.rmse_m * 1e3, s.p_value, s.score, s.improved,
                       s.significant ? " *" : "");
    }
    double load[1] = {0.0};
    if (getloadavg(load, 1) == 1) load_sum += load[0];
    seconds += rep.seconds;
    const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    cpu_sum += cpu;
    const std::string truth = w.hidden.empty() ? "none" : w.hidden;
    const std::string named = audit::firstNamed(w, rep.findings);
    ++confusion[truth][named];
    if (w.hidden.empty()) {
      ++null_n;
      null_ok += named == "none";
    } else {
      ++hidden_n;
      correct += named == truth;
    }
    if (w.spin_max == 0.0) {
      ++spin_free;
      bool bad = false;
      for (const auto& f : rep.findings) bad = bad || audit::isSpinEffect(f.effect);
      spin_free_bad += bad;
    }
    // The law the audit ends with: the base's (ours) unless rebound_law replaced it; a
    // speed-dependent world is ours plus restitution_speed_dependence.
    std::string found = rep.rebound_law.empty() ? "sliding_rolling" : rep.rebound_law;
    if (found == "sliding_rolling")
      for (const auto& f : rep.findings)
        if (f.effect == "restitution_speed_dependence") found = "speed_dependent_restitution";
    ++laws[w.law][found];
    std::string all;
    for (const auto& f : rep.findings) all += (all.empty() ? "" : ",") + f.effect;
    std::printf("%3d/%d %s -> named %s [%s] verdict %s, RMSE %.2f -> %.2f mm, "
                "spin %s, %.1f s wall, %.1f s CPU (load %.1f)\n",
                k + 1, worlds, w.describe().c_str(), named.c_str(),
                all.empty() ? "-" : all.c_str(), rep.verdict.c_str(), rep.base_rmse_m * 1e3,
                rep.final_rmse_m * 1e3, rep.spin_supported ? "supported" : "not supported",
                rep.seconds, cpu, load[0]);
    std::fflush(stdout);
  }
  std::vector<std::string> cols = audit::worldEffects();
  cols.push_back("rebound_law");
  cols.push_back("none");
  std::printf("\nconfusion matrix (rows: hidden effect, columns: first name)\n%-30s", "");
  for (size_t j = 0; j < cols.size(); ++j) std::printf(" %3zu", j + 1);
  std::printf("\n");
  for (size_t i = 0; i < cols.size(); ++i) {
    if (!confusion.count(cols[i])) continue;
    std::printf("%2zu %-27s", i + 1, cols[i].c_str());
    for (const auto& c : cols) std::printf(" %3d", confusion[cols[i]][c]);
    std::printf("\n");
  }
  const std::vector<std::string> lawcols = {"sliding_rolling", "per_axis_restitution",
                                            "linear_001", "speed_dependent_restitution"};
  std::printf("\nbase law (rows: world, columns: final law; per_axis and linear_001 are one law "
              "on spin-free data)\n%-30s", "");
  for (const auto& l : lawcols) std::printf(" %12.12s", l.c_str());
  std::printf("\n");
  for (const auto& l : lawcols) {
    if (!laws.count(l)) continue;
    std::printf("%-30s", l.c_str());
    for (const auto& c : lawcols) std::printf(" %12d", laws[l][c]);
    std::printf("\n");
  }
  std::printf("\nhidden effect named first: %d / %d = %.1f %%\n", correct, hidden_n,
              hidden_n ? 100.0 * correct / hidden_n : 0.0);
  std::printf("null worlds with only base-level findings: %d / %d = %.1f %%\n", null_ok, null_n,
              null_n ? 100.0 * null_ok / null_n : 0.0);
  std::printf("spin effects named on spin-free data: %d of %d worlds\n", spin_free_bad,
              spin_free);
  std::printf("mean audit time: %.1f s wall, %.1f s CPU (all threads) for %d trajectories (%d "
              "threads, mean load average %.1f on this machine's %u cores)\n",
              seconds / worlds, cpu_sum / worlds, shots, threads, load_sum / worlds,
              std::thread::hardware_concurrency());
  return 0;
}

BenchRegistrar reg("audit", "the audit in seeded random worlds: confusion matrix, time", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
