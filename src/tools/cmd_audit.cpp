// `topspin audit`: the model audit of docs/design/contracts.md section 8 (what the simulation gets
// wrong, its cause, the extended model and the gain).
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "bag_input.h"
#include "cli.h"
#include "frame_offset.h"
#include "package_paths.h"
#include "topspin/audit/audit.h"
#include "topspin/io/input_flaws.h"
#include "topspin/io/output_guard.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/sim/effects.h"

namespace topspin {
namespace cli {
namespace {

namespace fs = std::filesystem;

const char* kUsage =
    "usage: topspin audit --input FILE.csv|FILE.bag --out DIR [options]\n"
    "Fits the current model to measured trajectories (k-fold over trajectories), shows what it\n"
    "gets wrong, names the cause from the effect vocabulary (drag, magnus,\n"
    "spin_dependent_coefficients, spin_decay, wind, gravity_bias, table_offset,\n"
    "bounce_spin_friction, restitution_speed_dependence, rebound_law,\n"
    "spin_measurement_frame; spin effects only where the flight supports a spin), writes the\n"
    "extended model and\n"
    "measures the gain. Writes DIR/report.json, DIR/report.md, DIR/model.yaml,\n"
    "DIR/residuals.csv and PNG plots.\n\n"
    "  --input FILE.csv|.bag   trajectories (CSV of docs/design/contracts.md section 7; spin\n"
    "                          columns = known spin),\n"
    "                          or a rosbag of topspin/BallObservation (frame table)\n"
    "  --topic TOPIC           bag topic (default /topspin/observation)\n"
    "  --gap S                 bag: a pause longer than S starts a trajectory (default 0.15)\n"
    "  --out DIR               output folder (created; must not be the input)\n"
    "  --model MODEL           current model: preset name or YAML (default topspin)\n"
    "  --frame-offset DX,DY,DZ[,YAW]  input -> table frame: p_table = Rz(YAW deg) p + d\n"
    "                          (as in predict and tune; e.g. -1.37,0,-0.744 for\n"
    "                          ../shared/data/mpi-launcher)\n"
    "  --no-spin               ignore the spin columns (a latent spin, if the flight\n"
    "                          before the bounce supports one)\n"
    "  --spin-noise W          stated noise of the spin columns per axis [rad/s] (default 10)\n"
    "  --folds K               k of the k-fold split over trajectories (default 3)\n"
    "  --alpha A               significance level per candidate (default 0.001)\n"
    "  --min-gain G            least relative held-out RMSE gain of a finding (default 0.03)\n"
    "  --max-findings N        greedy rounds at most (default 4)\n"
    "  --pairs N               a round without a significant candidate tries its best N\n"
    "                          candidates in pairs (default 4; 0: no pair step)\n"
    "  --candidates LIST       comma-separated effects to try (default: all)\n"
    "  --threads N             worker threads (default 2)\n"
    "  --derivatives D         automatic (default: autodiff through the flight law's RK4 in\n"
    "                          the blocks that had central differences, tune's joint fits;\n"
    "                          forward differences elsewhere) | everywhere | numeric\n"
    "                          (docs/results/fit_derivatives.md)\n"
    "  --strict                the first flawed row or message is an error (exit 2); by\n"
    "                          default it is dropped, named on stderr and counted in\n"
    "                          report.json (input_flaws)\n"
    "  --skip-bad-rows         the default (kept for old scripts)\n"
    "  --no-plots              do not call the plot script\n"
    "  --quiet                 no progress lines on stderr\n";

/// $TOPSPIN_AUDIT_PLOT_SCRIPT, else scripts/audit_plots.py of the installed package beside this
/// program, else of the package on ROS_PACKAGE_PATH (package_paths.h).
std::string plotScript() {
  if (const char* env = std::getenv("TOPSPIN_AUDIT_PLOT_SCRIPT")) return env;
  const std::string found = findPackageFile("scripts/audit_plots.py");
  return found.empty() ? "scripts/audit_plots.py (installed beside topspin or on ROS_PACKAGE_PATH)"
                       : found;
}

/// Runs the plot script into a scratch folder, then moves the PNGs into `dir`.
std::vector<std::string> makePlots(const std::string& dir, std::string* note) {
  const std::string script = plotScript();
  if (!fs::exists(script)) {
    *note = "Plots were not made: the plot script " + script + " was not found.";
    return {};
  }
  const std::string tmp = dir + "/.plots-" + std::to_string(::getpid());
  fs::create_directories(tmp);
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + dir + "/residuals.csv' '" +
                          tmp + "' > '" + tmp + "/log.txt' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::vector<std::string> pngs;
  if (rc != 0) {
    std::string log;
    if (FILE* f = std::fopen((tmp + "/log.txt").c_str(), "r")) {
      char buf[512];
      while (std::fgets(buf, sizeof(buf), f)) log = buf;  // keep the last line
      std::fclose(f);
    }
    *note = "Plots were not made: the plot script failed (exit " + std::to_string(rc) +
            "): " + log;
  } else {
    for (const auto& e : fs::directory_iterator(tmp)) {
      if (e.path().extension() != ".png") continue;
      fs::rename(e.path(), fs::path(dir) / e.path().filename());
      pngs.push_back(e.path().filename().string());
    }
    std::sort(pngs.begin(), pngs.end());
  }
  fs::remove_all(tmp);
  return pngs;
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, std::string(kUsage) + kSetupUsage);
  if (a.help()) return 0;
  const std::string input = a.required("input");
  const std::string out = a.required("out");
  const std::string model_name = a.str("model", "topspin");
  const FrameTransform frame = parseFrame(a.str("frame-offset"));
  const bool no_spin = a.flag("no-spin");
  audit::AuditOptions opt;
  opt.folds = a.integer("folds", opt.folds, 2, 20);
  opt.alpha = a.num("alpha", opt.alpha, 1e-12, 0.5);
  opt.min_gain = a.num("min-gain", opt.min_gain, 0.0, 0.99);
  opt.max_findings = a.integer("max-findings", opt.max_findings, 0, 9);
  opt.pair_candidates = a.integer("pairs", opt.pair_candidates, 0, 8);
  opt.threads = a.integer("threads", opt.threads, 1, 64);
  if (!audit::parseDerivatives(a.str("derivatives", "automatic"), &opt.derivatives))
    throw UsageError("unknown --derivatives '" + a.str("derivatives") +
                     "' (automatic, everywhere or numeric)");
  opt.spin_noise = a.num("spin-noise", opt.spin_noise, 0.0, 1000.0);
  const std::string cands = a.str("candidates");
  const std::string topic = a.str("topic", "/topspin/observation");
  const double gap = a.num("gap", 0.15, 1e-3, 60.0);
  RecordingOptions ro;
  ro.strict = a.flag("strict");
  ro.topic = topic;
  ro.bag_gap_s = gap;
  ro.min_samples = 12;  // runAudit uses trajectories of 12 samples or more: name the rest
  (void)a.flag("skip-bad-rows");
  const bool no_plots = a.flag("no-plots");
  const bool quiet = a.flag("quiet");
  const physics::Setup setup = setupFlag(&a);
  a.finish();

  if (!cands.empty()) {
    std::stringstream ss(cands);
    std::string e;
    while (std::getline(ss, e, ',')) {
      bool known = false;
      for (const auto& n : audit::vocabulary()) known = known || n == e;
      if (!known) throw UsageError("--candidates: unknown effect '" + e + "'");
      opt.candidates.push_back(e);
    }
  }
  [[maybe_unused]] const bool is_bag = fs::path(input).extension().string() == ".bag";
#ifndef TOPSPIN_WITH_ROS
  if (is_bag)
    throw UsageError("bag input needs the ROS layer, which this build does not have; convert "
                     "the bag to the trajectory CSV");
#endif
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw UsageError("--out " + out + " exists and is not a folder");
  if (fs::exists(input, ec) && fs::exists(out, ec) && fs::equivalent(input, out, ec))
    throw UsageError("--out must not be the input");
  try {  // the files written into DIR, by identity (the input may lie inside DIR)
    io::checkOutputs({{"--input", input}, {"--model", model_name}},
                     {{"--out", out + "/residuals.csv"}, {"--out", out + "/model.yaml"},
                      {"--out", out + "/report.md"}, {"--out", out + "/report.json"}},
                     true);
  } catch (const io::OutputError& e) {
    throw UsageError(e.what());
  }
  physics::Model model;
  try {
    model = physics::loadModel(model_name);
  } catch (const physics::ModelError& e) {
    throw UsageError(e.what());
  }
  model = onSetup(model, setup);
  io::InputFlaws flaws;
  std::vector<io::Trajectory> trajs = readRecording(input, ro, &flaws);
  flaws.print(stderr, "topspin audit");
  if (!flaws.empty()) std::cerr << "topspin audit: " << input << ": " << flaws.summary() << "\n";
  for (auto& tr : trajs) {
    for (auto& p : tr.p) p = frame.toTable(p);
    if (no_spin) tr.has_spin = false;
  }
  if (!quiet) opt.progress = [](const std::string& line) { std::cerr << "[audit] " << line << "\n"; };
  audit::AuditReport rep;
  try {
    rep = audit::runAudit(trajs, model, opt);
  } catch (const audit::AuditError& e) {
    throw UsageError(e.what());
  }
  // A non-finite figure is never a result (issue 20 item 4).
  std::vector<std::pair<std::string, double>> figures = {{"base RMSE", rep.base_rmse_m},
                                                         {"final RMSE", rep.final_rmse_m}};
  for (const auto& f : rep.findings) {
    figures.emplace_back(f.effect + " RMSE before", f.rmse_before_m);
    figures.emplace_back(f.effect + " RMSE after", f.rmse_after_m);
  }
  for (const auto& f : figures)
    if (!std::isfinite(f.second))
      throw std::runtime_error("the audit's " + f.first + " is not finite (" +
                               io::plausibilityNumber(f.second) +
                               "): the fit failed on these data; nothing written");
  // Everything computed: now write, each file atomically, report.json last.
  fs::create_directories(out);
  io::writeFileAtomic(out + "/residuals.csv", audit::residualCsv(rep));
  io::writeFileAtomic(out + "/model.yaml", physics::modelToYaml(offSetup(rep.final_model, setup)));
  std::string note;
  std::vector<std::string> plots;
  if (no_plots) {
    note = "Plots were not made (--no-plots).";
  } else {
    plots = makePlots(out, &note);
  }
  if (!note.empty()) std::cerr << "topspin audit: warning: " << note << "\n";
  io::writeFileAtomic(out + "/report.md",
                      audit::reportMarkdown(rep, plots, note) + "\n" + flaws.markdown());
  io::writeFileAtomic(out + "/report.json",
                      io::insertJsonKey(audit::reportJson(rep), "input_flaws", flaws.json()));
  std::printf("verdict %s: held-out RMSE %.2f mm -> %.2f mm", rep.verdict.c_str(),
              rep.base_rmse_m * 1e3, rep.final_rmse_m * 1e3);
  for (const auto& f : rep.findings) std::printf(", %s", f.effect.c_str());
  std::printf(" (%zu trajectories, %.1f s; input: %s); wrote %s/report.json\n",
              rep.trajectory_ids.size(), rep.seconds, flaws.summary().c_str(), out.c_str());
  return 0;
}

Registrar reg("audit", "model audit: what the simulation gets wrong, the cause, the gain", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
