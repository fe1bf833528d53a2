// `topspin bench spin`: spin from the brand (001 sections III-IV) against truth. Random shots
// with spins 60-600 rad/s about random axes are filmed at 120 fps by the two simulated pan-tilt
// long-lens heads; after k = 3..20 frames the rate and axis errors of the brand estimate are
// collected, with and without a coarse trajectory prior (which resolves the rate's 2π/T
// alias above π/T = 377 rad/s at 120 fps). The bounce-point error of a prediction from the
// true state at frame 10 with the measured spin is compared with no spin and the true spin
// (001 Table I Method 3 against Method 1, in our scene).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>

#include "bench.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/brand_scene.h"
#include "topspin/sim/scene.h"

namespace topspin {
namespace cli {
namespace {

const char* kUsage =
    "usage: topspin bench spin [--shots N] [--seed S] [--frames K] [--json FILE]\n"
    "Spin from the brand on simulated pan-tilt long-lens views at 120 fps: median rate error [%]\n"
    "and axis error [deg] after k frames (k = 3..K), spins 60-600 rad/s about random axes;\n"
    "bounce-point error with the measured spin. --json writes spin_rate_error_median_pct and\n"
    "spin_axis_error_median_deg (k = 10, with the trajectory prior) and the whole table.\n\n"
    "  --shots N      random shots (default 100)\n"
    "  --seed S       random seed (default 1)\n"
    "  --frames K     largest k (default 20, at least 10)\n"
    "  --prior-rate F relative rate error of the trajectory prior (default 0.3)\n"
    "  --prior-axis D axis error of the trajectory prior [deg] (default 20)\n"
    "  --json FILE    summary JSON\n";

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::vector<double> rate, axis;
  int valid = 0, wrong = 0, total = 0;
};

Eigen::Vector3d perturb(const Eigen::Vector3d& w, double rate_err, double axis_deg,
                        std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d perp = w.unitOrthogonal();
  perp = Eigen::AngleAxisd(std::uniform_real_distribution<double>(0, 2 * M_PI)(rng),
                           w.normalized()) * perp;
  const Eigen::Vector3d axis =
      Eigen::AngleAxisd(axis_deg * M_PI / 180 * std::abs(g(rng)), perp) * w.normalized();
  return axis * w.norm() * std::max(0.1, 1.0 + rate_err * g(rng));
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  const int shots = a.integer("shots", 100, 1, 100000);
  const int seed = a.integer("seed", 1, 0, 2147483647);
  const int K = a.integer("frames", 20, 10, 200);
  const double prior_rate = a.num("prior-rate", 0.3, 0.0, 2.0);
  const double prior_axis = a.num("prior-axis", 20.0, 0.0, 90.0);
  const std::string json = a.str("json");
  a.finish();

  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  sim::ShotConfig sc;
  sc.shots = shots;
  sc.seed = static_cast<std::uint64_t>(seed);
  sc.spin_min = 60;
  sc.spin_max = 600;
  sc.spin_axes = "any";
  sc.speed_min = 4;
  sc.speed_max = 12;
  const std::vector<physics::BallState> starts = sim::generateShots(sc, model);
  sim::BrandSceneConfig cfg;
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 7919 + 13);
  std::vector<Row> rows_prior(K + 1), rows_none(K + 1);
  std::vector<double> bounce_brand, bounce_none, bounce_true;
  std::map<std::string, int> reasons10, notes;  // why the k = 10 estimate was refused
  const int k_pred = 10;
  for (size_t i = 0; i < starts.size(); ++i) {
    const physics::BallState& s0 = starts[i];
    std::vector<double> times;
    for (int k = 0; k < K; ++k) times.push_back(s0.t + k / cfg.rate_hz);
    const std::vector<physics::BallState> truth = prop.statesAt(s0, times);
    Eigen::Quaterniond q0(Eigen::AngleAxisd(
        std::uniform_real_distribution<double>(0, 2 * M_PI)(rng),
        Eigen::Vector3d::Random().normalized()));
    const Eigen::Vector3d prior = perturb(s0.w, prior_rate, prior_axis, rng);
    std::mt19937_64 film_rng = rng;  // the same frames with and without the prior
    const auto with = sim::filmBrandSpin(cfg, truth, q0, prior, film_rng);
    film_rng = rng;
    const auto without = sim::filmBrandSpin(cfg, truth, q0, std::nullopt, film_rng);
    rng.discard(1000);
    if (!with[9].estimate.valid) ++reasons10[with[9].estimate.reason];
    for (int k = 0; k < 10; ++k)
      for (const std::string& n : with[k].notes) ++notes[n];
    for (int k = 3; k <= K; ++k) {
      for (int mode = 0; mode < 2; ++mode) {
        const sim::BrandFrame& f = (mode == 0 ? with : without)[k - 1];
        Row& row = (mode == 0 ? rows_prior : rows_none)[k];
        ++row.total;
        if (!f.estimate.valid) continue;
        ++row.valid;
        const double re = sim::rateErrorPct(f.estimate.w, truth[k - 1].w);
        const double ae = sim::axisErrorDeg(f.estimate.w, truth[k - 1].w);
        row.rate.push_back(re);
        row.axis.push_back(ae);
        if (re > 30 || ae > 30) ++row.wrong;
      }
    }
    // Bounce point predicted from the true state at frame k_pred with each spin.
    const sim::ShotTruth st = sim::flyShot("b", s0, model);
    if (!st.has_bounce) continue;
    physics::FlyOptions opt;
    opt.max_bounces = 1;
    opt.record = false;
    auto bounceErr = [&](const Eigen::Vector3d& w) {
      physics::BallState s = truth[k_pred - 1];
      s.w = w;
      const physics::FlightResult r = prop.fly(s, opt);
      const physics::Event* b = r.firstBounce();
      return b ? (b->before.p.head<2>() - st.bounce.before.p.head<2>()).norm() : std::nan("");
    };
    const sim::BrandFrame& f = with[k_pred - 1];
    const double en = bounceErr(Eigen::Vector3d::Zero()), et = bounceErr(truth[k_pred - 1].w),
                 eb = bounceErr(f.estimate.valid ? f.estimate.w : prior);
    if (!std::isfinite(en) || !std::isfinite(et) || !std::isfinite(eb)) continue;
    bounce_none.push_back(en);
    bounce_true.push_back(et);
    bounce_brand.push_back(eb);
  }
  std::printf("spin from the brand: %d shots, spin 60-600 rad/s, random axes, %.0f fps, 2 heads\n",
              shots, cfg.rate_hz);
  std::printf("trajectory prior: rate error sigma %.0f %%, axis error |N(0,%.0f deg)|\n",
              prior_rate * 100, prior_axis);
  std::printf("%3s | %-36s | %-36s\n", "", "with trajectory prior", "brand alone");
  std::printf("%3s | %7s %9s %9s %7s | %7s %9s %9s %7s\n", "k", "valid%", "rate[%]", "axis[deg]",
              "wrong%", "valid%", "rate[%]", "axis[deg]", "wrong%");
  for (int k = 3; k <= K; ++k) {
    const Row& p = rows_prior[k];
    const Row& n = rows_none[k];
    std::printf("%3d | %7.1f %9.2f %9.2f %7.1f | %7.1f %9.2f %9.2f %7.1f\n", k,
                100.0 * p.valid / p.total, median(p.rate), median(p.axis), 100.0 * p.wrong / p.total,
                100.0 * n.valid / n.total, median(n.rate), median(n.axis), 100.0 * n.wrong / n.total);
  }
  std::printf("\nk = 10 refusals (with prior):");
  for (const auto& kv : reasons10) std::printf(" [%s] %d;", kv.first.c_str(), kv.second);
  std::printf("\nper-camera recognition, frames 1-10:");
  for (const auto& kv : notes) std::printf(" [%s] %d;", kv.first.c_str(), kv.second);
  std::printf("\n");
  const double b_none = median(bounce_none), b_brand = median(bounce_brand),
               b_true = median(bounce_true);
  std::printf("\nbounce-point error, prediction from the true state at frame %d (median, %zu shots):\n"
              "  no spin (001 Method 1) %.1f mm, brand spin (Method 3; the prior where refused) %.1f mm, true spin %.1f mm\n",
              k_pred, bounce_none.size(), b_none * 1e3, b_brand * 1e3, b_true * 1e3);
  const Row& r10 = rows_prior[10];
  std::printf("\nk = 10: rate error median %.2f %% (target <= 3), axis error median %.2f deg "
              "(target <= 5)\n", median(r10.rate), median(r10.axis));
  if (!json.empty()) {
    std::ofstream out(json);
    if (!out) throw UsageError("cannot write --json " + json);
    auto num = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("null"); };
    out << "{\"shots\": " << shots << ", \"frames\": 10"
        << ", \"spin_rate_error_median_pct\": " << num(median(r10.rate))
        << ", \"spin_axis_error_median_deg\": " << num(median(r10.axis))
        << ", \"spin_valid_fraction\": " << num(double(r10.valid) / r10.total)
        << ", \"bounce_error_median_m\": {\"no_spin\": " << num(b_none)
        << ", \"brand_spin\": " << num(b_brand) << ", \"true_spin\": " << num(b_true) << "}"
        << ", \"by_k\": [";
    for (int k = 3; k <= K; ++k) {
      const Row& p = rows_prior[k];
      const Row& n = rows_none[k];
      out << (k > 3 ? ", " : "") << "{\"k\": " << k << ", \"rate_pct\": " << num(median(p.rate))
          << ", \"axis_deg\": " << num(median(p.axis))
          << ", \"valid\": " << num(double(p.valid) / p.total)
          << ", \"rate_pct_no_prior\": " << num(median(n.rate))
          << ", \"axis_deg_no_prior\": " << num(median(n.axis))
          << ", \"valid_no_prior\": " << num(double(n.valid) / n.total) << "}";
    }
    out << "]}\n";
  }
  return 0;
}

BenchRegistrar reg("spin", "spin from the brand: rate/axis error after k frames, bounce effect", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
