// `topspin tune` (docs/design/contracts.md section 6, issue 8): fit the flight and rebound
// parameters of a model to a recording (trajectory CSV or rosbag), write the tuned model YAML and a
// report.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include "bag_input.h"
#include "cli.h"
#include "frame_offset.h"
#include "topspin/io/input_flaws.h"
#include "topspin/io/output_guard.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/tune/spin_prior.h"
#include "topspin/tune/tune.h"

namespace fs = std::filesystem;

namespace topspin {
namespace cli {
namespace {

const char* kUsage =
    "usage: topspin tune --input FILE.csv|FILE.bag --out FILE.yaml [options]\n"
    "Cuts the recording into flights (bounces stay inside; gaps, racket hits, net hits and balls\n"
    "leaving the table split), fits the model's shared parameters with per-flight latent initial\n"
    "states (and spins when the data carry none) with Ceres, writes the tuned model YAML.\n\n"
    "  --input FILE            trajectory CSV (docs/design/contracts.md section 7) or rosbag\n"
    "  --topic T               bag topic of topspin/BallObservation (default /topspin/observation)\n"
    "  --out FILE.yaml         tuned model (never the input); predict/audit/nodelets take it\n"
    "  --report FILE.md|json   fit quality and parameter uncertainty (by the extension)\n"
    "  --model BASE            base model, preset or YAML (default topspin)\n"
    "  --objective O           lsq (robust least squares, default) | minimax (000)\n"
    "  --fit LIST              comma-separated: e,kd,km,mu,g,slope,table,sd (default e,kd,km,mu;\n"
    "                          the restitution e is always fitted; km needs known spin; sd is\n"
    "                          the spin drag c_DS, C_D += c_DS r|w|/|u|, spin_axis_dependent only)\n"
    "  --fit-spin-drag         add sd (c_DS) to the fitted parameters\n"
    "  --no-spin               ignore the spin columns: spin is a latent per flight\n"
    "  --pre-bounce            fit the flight only: each flight's samples before its first\n"
    "                          bounce, 3 cm or more above contact (kd, km, g, sd; the rebound\n"
    "                          and table are the base model's; tune them after with --model\n"
    "                          THIS.yaml --fit e,mu,table on the whole flights)\n"
    "  --learn-spin-prior      also write the mean and covariance of the flights' spins (the\n"
    "                          latent ones, or the given ones) as the model's spin_prior block\n"
    "                          (topspin predict --spin-prior)\n"
    "  --frame-offset DX,DY,DZ[,YAW]  input -> table frame: p_table = Rz(YAW deg) p + d\n"
    "  --sigma M               noise scale of the robust loss [m] (default 0.003)\n"
    "  --max-gap S             a sample gap longer than this splits a flight [s] (default 0.05)\n"
    "  --min-flights N         fewer flights is an error (default 3)\n"
    "  --threads N             worker threads (default 2)\n"
    "  --derivatives D         automatic (default: autodiff through the flight law's RK4 in\n"
    "                          the blocks that had central differences, tune's joint fits;\n"
    "                          forward differences elsewhere) | everywhere | numeric\n"
    "                          (docs/results/fit_derivatives.md)\n"
    "  --strict                the first flawed row or message is an error (exit 2); by\n"
    "                          default it is dropped, named on stderr and counted in the\n"
    "                          summary and the report (input_flaws)\n"
    "  --skip-bad-rows         the default (kept for old scripts)\n"
    "  --quiet                 no progress on stderr\n"
    "  --exclude-factor K      leave out of the shared fit a flight the base cannot fly: its\n"
    "                          start RMSE above max(K x the median flight's, 10 x --sigma)\n"
    "                          (default 5; 0 keeps every flight); named in the report\n";

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) v.push_back(item);
  return v;
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, std::string(kUsage) + kSetupUsage);
  if (a.help()) return 0;
  const std::string input = a.required("input");
  const std::string out = a.required("out");
  const std::string topic = a.str("topic", "/topspin/observation");
  const std::string report = a.str("report");
  tune::TuneOptions opt;
  if (!tune::parseObjective(a.str("objective", "lsq"), &opt.objective))
    throw UsageError("unknown --objective '" + a.str("objective") + "' (lsq or minimax)");
  if (a.has("fit")) opt.fit = splitList(a.str("fit"));
  if (a.flag("fit-spin-drag") &&
      std::find(opt.fit.begin(), opt.fit.end(), "sd") == opt.fit.end())
    opt.fit.push_back("sd");
  const bool no_spin = a.flag("no-spin");
  const bool pre_bounce = a.flag("pre-bounce");
  const bool learn_prior = a.flag("learn-spin-prior");
  const FrameTransform frame = parseFrame(a.str("frame-offset"));
  opt.sigma = a.num("sigma", opt.sigma, 0.0, 1.0);
  tune::SegmentOptions seg;
  seg.max_gap = a.num("max-gap", seg.max_gap, 1e-4, 10.0);
  opt.min_flights = static_cast<size_t>(a.integer("min-flights", 3, 1, 100000));
  opt.threads = a.integer("threads", 2, 1, 64);
  if (!audit::parseDerivatives(a.str("derivatives", "automatic"), &opt.derivatives))
    throw UsageError("unknown --derivatives '" + a.str("derivatives") +
                     "' (automatic, everywhere or numeric)");
  RecordingOptions ro;
  ro.strict = a.flag("strict");
  ro.topic = topic;
  ro.bag_gap_s = std::numeric_limits<double>::infinity();  // one recording: segmentFlights cuts
  (void)a.flag("skip-bad-rows");
  const bool quiet = a.flag("quiet");
  physics::Model base;
  try {
    base = physics::loadModel(a.str("model", "topspin"));
  } catch (const physics::ModelError& e) {
    throw UsageError(e.what());
  }
  const physics::Setup setup = setupFlag(&a);
  base = onSetup(base, setup);
  opt.exclude_factor = a.num("exclude-factor", opt.exclude_factor, 0.0, 1e6);
  a.finish();
  if (!report.empty()) {
    const std::string ext = fs::path(report).extension().string();
    if (ext != ".md" && ext != ".json")
      throw UsageError("--report must end in .md or .json, got '" + report + "'");
  }
  try {
    io::checkOutputs({{"--input", input}, {"--model", a.str("model")}},
                     {{"--out", out}, {"--report", report}});
  } catch (const io::OutputError& e) {
    throw UsageError(e.what());
  }
  std::error_code ec;
  if (!fs::exists(input, ec)) throw UsageError(input + ": no such file");

  io::InputFlaws flaws;
  std::vector<io::Trajectory> trajs = readRecording(input, ro, &flaws);
  flaws.print(stderr, "topspin tune");
  bool have_spin = !trajs.empty();
  for (auto& tr : trajs) {
    for (auto& p : tr.p) p = frame.toTable(p);
    tr.spin = frame.R * tr.spin;
    if (no_spin) tr.has_spin = false;
    have_spin = have_spin && tr.has_spin;
  }
  opt.spin_known = have_spin;
  if (!opt.spin_known) {
    std::vector<std::string> kept;
    for (const auto& n : opt.fit)
      if (n != "km") kept.push_back(n);
    if (kept.size() != opt.fit.size() && a.has("fit"))
      std::fprintf(stderr, "topspin tune: warning: km is not fitted: the spin is unknown, so it "
                           "is a latent per flight\n");
    opt.fit = kept;
  }
  std::vector<tune::Flight> flights = tune::segmentFlights(trajs, base, seg);
  if (pre_bounce) {
    for (const auto& n : opt.fit)
      if (n == "mu" || n == "slope" || n == "table")
        throw UsageError("--pre-bounce fits the flight only; '" + n +
                         "' is a rebound or table parameter (fit it after, on the whole flights)");
    const size_t before = flights.size();
    flights = tune::preBounceFlights(flights, base, seg.min_samples);
    if (!quiet)
      std::fprintf(stderr, "[tune] --pre-bounce: %zu of %zu flights keep a flight phase\n",
                   flights.size(), before);
  }
  if (!quiet) {
    std::fprintf(stderr, "[tune] %zu recordings -> %zu flights (spin %s, objective %s)\n",
                 trajs.size(), flights.size(), opt.spin_known ? "known" : "latent",
                 tune::toString(opt.objective));
    opt.progress = [](const std::string& s) { std::cerr << "[tune] " << s << "\n"; };
  }
  tune::TuneResult r;
  try {
    r = tune::tuneModel(flights, base, opt);
  } catch (const tune::TuneError& e) {
    throw UsageError(input + ": " + e.what());
  }
  if (pre_bounce) {
    // No sample reaches the table, so the restitution (always in θ) has no data: the base
    // model's rebound and table are kept and the restitution is not reported as fitted.
    r.model.rebound = base.rebound;
    r.model.table = base.table;
    r.parameters.erase(std::remove_if(r.parameters.begin(), r.parameters.end(),
                                      [](const tune::Parameter& p) {
                                        return p.name == "restitution";
                                      }),
                       r.parameters.end());
  }
  // A non-finite figure is never a result (issue 20 item 4): no model with "+- nan".
  for (const auto& f : {std::make_pair("RMSE before", r.rmse_before_m),
                        std::make_pair("RMSE after", r.rmse_after_m)})
    if (!std::isfinite(f.second))
      throw std::runtime_error(input + ": the tune's " + f.first + " is not finite (" +
                               io::plausibilityNumber(f.second) + "); nothing written");
  for (const auto& p : r.parameters)
    if (!std::isfinite(p.value) || !std::isfinite(p.sigma))
      throw std::runtime_error(input + ": the fitted " + p.name + " is " +
                               io::plausibilityNumber(p.value) + " +- " +
                               io::plausibilityNumber(p.sigma) +
                               ": the data do not determine it (leave it out of --fit); "
                               "nothing written");
  // The fitted values with their 1-σ as a comment header (the loader skips comments).
  std::string yaml = std::string("# topspin tune (") + tune::toString(r.objective) + "):";
  for (const auto& p : r.parameters) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), " %s %.6g +- %.2g;", p.name.c_str(), p.value, p.sigma);
    yaml += buf;
  }
  yaml += "\n" + physics::modelToYaml(offSetup(r.model, setup));
  if (learn_prior) {
    std::vector<Eigen::Vector3d> spins;
    for (size_t i = 0; i < r.flights.size(); ++i) {
      if (opt.spin_known)
        spins.push_back(r.flights[i].data.spin);
      else if (i < r.latents.size() && r.latents[i].size() >= 9)
        spins.emplace_back(r.latents[i][6], r.latents[i][7], r.latents[i][8]);
    }
    try {
      const tune::SpinPrior prior = tune::learnSpinPrior(spins);
      yaml += "\n" + tune::spinPriorYaml(prior);
      std::fprintf(stderr, "[tune] spin prior from %d flights: mean (%.1f %.1f %.1f) rad/s, sigma "
                   "(%.1f %.1f %.1f) rad/s\n", prior.flights, prior.mean.x(), prior.mean.y(),
                   prior.mean.z(), std::sqrt(prior.covariance(0, 0)),
                   std::sqrt(prior.covariance(1, 1)), std::sqrt(prior.covariance(2, 2)));
    } catch (const std::invalid_argument& e) {
      throw UsageError(input + ": --learn-spin-prior: " + e.what());
    }
  }
  io::writeFileAtomic(out, yaml);
  if (!report.empty())
    io::writeFileAtomic(report, fs::path(report).extension() == ".json"
                                    ? io::insertJsonKey(tune::reportJson(r), "input_flaws",
                                                        flaws.json())
                                    : tune::reportMarkdown(r) + "\n" + flaws.markdown());
  std::printf("tuned %zu flights (%s): RMSE %.2f -> %.2f mm, max %.2f -> %.2f mm;", r.flights.size(),
              tune::toString(r.objective), 1e3 * r.rmse_before_m, 1e3 * r.rmse_after_m,
              1e3 * r.max_err_before_m, 1e3 * r.max_err_after_m);
  for (const auto& p : r.parameters) std::printf(" %s %.5g +- %.2g", p.name.c_str(), p.value, p.sigma);
  if (!r.excluded.empty())
    std::printf("; %zu flights excluded (see the report)", r.excluded.size());
  std::printf("; input: %s; wrote %s\n", flaws.summary().c_str(), out.c_str());
  return 0;
}

Registrar reg("tune", "fit flight and rebound parameters to a recording (CSV or bag)", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
