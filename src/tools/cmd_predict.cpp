// `topspin predict` (docs/design/contracts.md section 6, contract): per trajectory, estimate the
// state from its first N samples only and predict its position at each later timestamp.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "bag_input.h"
#include "cli.h"
#include "frame_offset.h"
#include "topspin/eval/predict_score.h"
#include "topspin/estimation/methods.h"
#include "topspin/estimation/predictor.h"
#include "topspin/io/output_guard.h"
#include "topspin/io/printable.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/propagator.h"
#include "topspin/tune/spin_prior.h"

namespace topspin {
namespace cli {
namespace {

using eval::TrajectoryScore;

const char* kUsage =
    "usage: topspin predict --input FILE.csv --observe-frames N --out FILE.csv [options]\n"
    "For every trajectory: estimate the state from its first N samples only, then predict its\n"
    "position at each of its later timestamps. Output CSV trajectory,t,x,y,z (predicted).\n\n"
    "  --input FILE.csv        trajectories (docs/design/contracts.md section 7 CSV)\n"
    "  --observe-frames N      samples used for the estimate (>= the method's minimum)\n"
    "  --observe-fraction F    instead: the first F (0-1) of each trajectory's samples\n"
    "  --out FILE.csv          predicted positions (never the input file)\n"
    "  --estimates FILE.csv    state at the N-th sample: trajectory,t,x,y,z,vx,vy,vz,spin_x,..\n"
    "                          ..,net_contact_probability (P the predicted arc touches the net)\n"
    "  --spin-source S         none | given (the input's spin columns) | estimate (default)\n"
    "  --model MODEL           preset name or YAML (default topspin)\n"
    "  --spin-prior            ours, spin estimated: use the model YAML's learnt spin_prior\n"
    "                          (topspin tune --learn-spin-prior) as the prior on the spin\n"
    "  --no-spin-evidence      ours, spin estimated: keep the free fit's spin even where a\n"
    "                          chi-square test says the window does not support it against\n"
    "                          the prior mean (default: the prior mean there)\n"
    "  --spin-rule R           ours, spin estimated: hard (default: the free fit only where a\n"
    "                          chi-square test keeps it, else the fit at the prior mean) | soft\n"
    "                          | soft-laplace (their average weighted by the BIC / Laplace\n"
    "                          evidence; docs/results/spin_prior.md)\n"
    "  --spin-null N           ours, spin estimated: the rule's no-spin model holds the spin at\n"
    "                          zero (default) | prior-mean (they differ with --spin-prior)\n"
    "  --spin-covariance FILE.csv  the estimate's spin covariance per trajectory (input frame):\n"
    "                          trajectory,spin_xx,spin_xy,spin_xz,spin_yy,spin_yz,spin_zz\n"
    "  --method M              ours (default, Ceres fit) | ekf | chen (000) | nakashima (002)\n"
    "  --noise M               position noise sigma of the input per axis [m] (default 0.002)\n"
    "  --frame-offset DX,DY,DZ[,YAW]  input -> table frame: p_table = Rz(YAW deg) p + d; the\n"
    "                          output is written back in the input's frame (default 0,0,0,0)\n"
    "  --score FILE.csv        also score the prediction against the input's later samples:\n"
    "                          bounce-point error and position error 0.1/0.2/0.3 s ahead\n"
    "  --classes FILE.csv      with --score: group the summary by the 'spin_class' column of\n"
    "                          this CSV (rows keyed by 'trajectory')\n"
    "  --strict                the first flawed row is an error (exit 2); by default a flawed\n"
    "                          row (missing field, NaN, repeated stamp, ...) is dropped, named\n"
    "                          on stderr and counted in the summary (contracts section 10)\n"
    "  --skip-bad-rows         the default (kept for old scripts)\n"
    "  --net-floor M           measurement sigma floor at the net [m] (default 0.005): the arc\n"
    "                          stops at the net only > 3 sigma below its top\n";

/// docs/design/contracts.md section 7: columns other than the contracted ones are ignored, and said
/// so on stderr. A column that looks like a misspelt spin column (starts with "spin" but is not
/// spin_x/spin_y/spin_z) is an error: ignoring it would silently drop the given spin.
void checkColumns(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(path + ":0: cannot open the file");
  std::string line;
  int lineno = 0;
  const std::set<std::string> known = {"trajectory", "t", "x", "y", "z",
                                        "spin_x", "spin_y", "spin_z"};
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line = line.substr(3);  // BOM
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> cols;
    if (io::looksBinary(line) || !io::splitCsvLine(line, &cols)) return;  // the reader names it
    std::string ignored;
    for (const std::string& col : cols) {
      if (known.count(col)) continue;
      if (col.rfind("spin", 0) == 0)
        throw UsageError(path + ":" + std::to_string(lineno) + ": unknown column '" +
                         io::printable(col) + "' (spin columns are spin_x,spin_y,spin_z)");
      if (ignored.size() < 200) ignored += (ignored.empty() ? "'" : ", '") + io::printable(col) + "'";
    }
    if (!ignored.empty())
      std::cerr << "topspin predict: " << path << ":" << lineno << ": ignoring column(s) "
                << ignored << " (docs/design/contracts.md section 7)\n";
    return;
  }
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, std::string(kUsage) + kSetupUsage);
  if (a.help()) return 0;
  const std::string input = a.required("input");
  const double fraction = a.num("observe-fraction", 0.0, 0.01, 0.99);
  if (a.has("observe-frames") == a.has("observe-fraction"))
    throw UsageError("give one of --observe-frames N and --observe-fraction F");
  const int min_frames = a.has("observe-frames") ? 1 : 0;
  const int frames = a.integer("observe-frames", 0, min_frames, 1000000);
  const std::string out = a.required("out");
  const std::string estimates_path = a.str("estimates");
  estimation::MethodOptions mo;
  if (!estimation::parseSpinSource(a.str("spin-source", "estimate"), &mo.spin))
    throw UsageError("unknown --spin-source '" + a.str("spin-source") +
                     "' (none, given or estimate)");
  if (!estimation::parseMethod(a.str("method", "ours"), &mo.method))
    throw UsageError("unknown --method '" + a.str("method") +
                     "' (ours, ekf, chen or nakashima)");
  mo.noise_sigma = a.num("noise", 0.002, 1e-5, 0.5);
  physics::Model model;
  try {
    model = physics::loadModel(a.str("model", "topspin"));
  } catch (const physics::ModelError& e) {
    throw UsageError(e.what());
  }
  mo.spin_evidence = !a.flag("no-spin-evidence");
  if (!estimation::parseSpinRule(a.str("spin-rule", "hard"), &mo.spin_rule))
    throw UsageError("--spin-rule must be hard, soft, soft-laplace or free, not '" +
                     a.str("spin-rule") + "'");
  const std::string spin_cov_path = a.str("spin-covariance");
  const std::string null_spin = a.str("spin-null", "zero");
  if (null_spin != "prior-mean" && null_spin != "zero")
    throw UsageError("--spin-null must be prior-mean or zero, not '" + null_spin + "'");
  mo.spin_null_at_zero = null_spin == "zero";
  if (a.flag("spin-prior")) {
    if (mo.method != estimation::Method::kOurs || mo.spin != estimation::SpinSource::kEstimate)
      throw UsageError("--spin-prior needs --method ours and --spin-source estimate");
    const std::string path = a.str("model", "topspin");
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    tune::SpinPrior prior;
    bool found = false;
    try {
      found = in && tune::readSpinPrior(text.str(), path, &prior);
    } catch (const std::runtime_error& e) {
      throw UsageError(std::string("--spin-prior: ") + e.what());
    }
    if (!found)
      throw UsageError("--spin-prior: model " + path + " has no spin_prior block (learn one "
                       "with topspin tune --learn-spin-prior)");
    mo.use_spin_prior = true;
    mo.spin_prior_mean = prior.mean;
    mo.spin_prior_covariance = prior.covariance;
  }
  const physics::Setup setup = setupFlag(&a);
  model = onSetup(model, setup);
  estimation::PredictionRequest net_request;  // the net decision (contracts.md section 12)
  net_request.net_sigma_floor = a.num("net-floor", net_request.net_sigma_floor, 0.0, 0.5);
  const FrameTransform frame = parseFrame(a.str("frame-offset"));
  const std::string score_path = a.str("score");
  const std::string classes_path = a.str("classes");
  RecordingOptions ro;
  ro.strict = a.flag("strict");
  (void)a.flag("skip-bad-rows");
  a.finish();
  if (!classes_path.empty() && score_path.empty()) throw UsageError("--classes needs --score");
  try {
    io::checkOutputs({{"--input", input}, {"--classes", classes_path},
                      {"--model", a.str("model")}},
                     {{"--out", out}, {"--estimates", estimates_path}, {"--score", score_path},
                      {"--spin-covariance", spin_cov_path}});
  } catch (const io::OutputError& e) {
    throw UsageError(e.what());
  }
  if (fraction == 0.0 && static_cast<size_t>(frames) < estimation::minimumSamples(mo))
    throw UsageError("--observe-frames " + std::to_string(frames) + " is fewer than the " +
                     std::to_string(estimation::minimumSamples(mo)) + " samples method '" +
                     estimation::toString(mo.method) + "' needs");

  if (input.size() < 4 || input.compare(input.size() - 4, 4, ".bag") != 0) checkColumns(input);
  io::InputFlaws flaws;
  const std::vector<io::Trajectory> trajs = readRecording(input, ro, &flaws);
  flaws.print(stderr, "topspin predict");
  if (trajs.empty()) throw UsageError(input + ": no trajectories");
  if (mo.spin == estimation::SpinSource::kGiven && !trajs.front().has_spin)
    throw UsageError("--spin-source given needs the columns spin_x,spin_y,spin_z in " + input);

  std::vector<io::Trajectory> predicted;
  std::ostringstream est_csv;
  est_csv.precision(9);
  est_csv << "trajectory,t,x,y,z,vx,vy,vz,spin_x,spin_y,spin_z,net_contact_probability\n";
  std::ostringstream cov_csv;
  cov_csv.precision(9);
  cov_csv << "trajectory,spin_xx,spin_xy,spin_xz,spin_yy,spin_yz,spin_zz\n";
  std::vector<TrajectoryScore> scores;
  int skipped = 0, net_stops = 0, net_crossings = 0;
  for (const io::Trajectory& tr : trajs) {
    const int nf = fraction > 0.0
                           ? std::max(static_cast<int>(estimation::minimumSamples(mo)),
                                      static_cast<int>(std::ceil(fraction * tr.size())))
                           : frames;
    if (tr.size() <= static_cast<size_t>(nf)) {
      std::fprintf(stderr,
                   "topspin predict: skipped trajectory '%s': %zu samples, needs more than %d "
                   "(observe %d, predict the rest)\n",
                   tr.id.c_str(), tr.size(), nf, nf);
      ++skipped;
      continue;
    }
    estimation::Observations obs;
    for (int i = 0; i < nf; ++i) {
      obs.t.push_back(tr.t[i]);
      obs.p.push_back(frame.toTable(tr.p[i]));
    }
    mo.given_spin = frame.R * tr.spin;
    const estimation::TrajectoryEstimate e = estimation::estimateWith(obs, model, mo);
    if (!e.ok) {
      std::fprintf(stderr, "topspin predict: skipped trajectory '%s': cannot estimate: %s\n",
                   tr.id.c_str(), e.message.c_str());
      ++skipped;
      continue;
    }
    const std::vector<double> later(tr.t.begin() + nf, tr.t.end());
    // Through the net plane unless clearly into the net, judged from the estimate's covariance.
    estimation::PredictionRequest nr = net_request;
    nr.integration_dt = 0.002;
    nr.horizon = std::max(0.05, tr.t.back() - e.state.t + 0.1);
    nr.with_covariance = e.has_cov;
    const estimation::NetAssessment net = estimation::assessNet(model, e.state, e.cov, nr);
    net_crossings += net.crosses;
    net_stops += net.stop;
    const physics::Model flown = estimation::flownModel(model, net);
    const std::vector<physics::BallState> states =
        physics::Propagator(flown).statesAt(e.state, later, 0.002);
    bool finite = e.state.p.allFinite() && e.state.v.allFinite() && e.state.w.allFinite();
    for (const auto& st : states) finite = finite && st.p.allFinite();
    if (!finite) {  // a non-finite figure is never a result (issue 20 item 4)
      std::fprintf(stderr, "topspin predict: skipped trajectory '%s': the prediction is not "
                   "finite (%s)\n", tr.id.c_str(),
                   io::implausibleVelocity(e.state.v.x(), e.state.v.y(), e.state.v.z()).c_str());
      ++skipped;
      continue;
    }
    io::Trajectory pt;
    pt.id = tr.id;
    for (size_t i = 0; i < states.size(); ++i) {
      pt.t.push_back(later[i]);
      pt.p.push_back(frame.fromTable(states[i].p));
    }
    predicted.push_back(pt);
    const Eigen::Vector3d p = frame.fromTable(e.state.p), v = frame.R.transpose() * e.state.v,
                          w = frame.R.transpose() * e.state.w;
    est_csv << io::csvField(tr.id) << ',' << e.state.t << ',' << p.x() << ',' << p.y() << ',' << p.z() << ','
            << v.x() << ',' << v.y() << ',' << v.z() << ',' << w.x() << ',' << w.y() << ','
            << w.z() << ',' << net.contact_probability << '\n';
    if (e.has_cov) {
      const Eigen::Matrix3d C =
          frame.R.transpose() * e.cov.bottomRightCorner<3, 3>() * frame.R;
      cov_csv << io::csvField(tr.id) << ',' << C(0, 0) << ',' << C(0, 1) << ',' << C(0, 2) << ','
              << C(1, 1) << ',' << C(1, 2) << ',' << C(2, 2) << '\n';
    }
    if (!score_path.empty()) {
      estimation::PredictionRequest req;
      req.plane.enabled = false;
      req.with_covariance = false;
      req.horizon = std::max(0.05, tr.t.back() - e.state.t + 0.1);
      const estimation::Prediction pred = estimation::predict(flown, e.state, e.cov, req);
      scores.push_back(eval::scoreTrajectory(tr, nf, pt, pred, frame.R, frame.d, model));
    }
  }
  if (predicted.empty()) {
    std::fprintf(stderr, "topspin predict: error: no trajectory could be predicted (%d skipped)\n",
                 skipped);
    return 1;
  }
  io::writeTrajectoryCsv(out, predicted, input);
  if (!estimates_path.empty()) io::writeFileAtomic(estimates_path, est_csv.str());
  if (!spin_cov_path.empty()) io::writeFileAtomic(spin_cov_path, cov_csv.str());
  std::printf("predicted %zu trajectories from %s observed frames (method %s, spin %s, model "
              "%s)%s; input: %s; wrote %s\n",
              predicted.size(),
              fraction > 0 ? ("the first " + std::to_string(fraction)).c_str()
                           : std::to_string(frames).c_str(),
              estimation::toString(mo.method),
              estimation::toString(mo.spin), model.name.c_str(),
              skipped ? (", " + std::to_string(skipped) + " skipped").c_str() : "",
              flaws.summary().c_str(), out.c_str());
  if (model.table.net)
    std::printf("setup %s: %d of %zu predicted arcs cross the net plane, %d stopped at the net "
                "(> %.0f sigma into it)\n",
                setup.name.c_str(), net_crossings, predicted.size(), net_stops,
                net_request.net_stop_sigmas);
  else
    std::printf("setup %s: no net\n", setup.name.c_str());
  if (!score_path.empty()) {
    std::map<std::string, std::string> classes;
    if (!classes_path.empty()) classes = eval::readClasses(classes_path);
    eval::writeScores(score_path, scores, classes);
  }
  return 0;
}

Registrar reg("predict", "estimate from the first N samples, predict the rest (CSV)", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
