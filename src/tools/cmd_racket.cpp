// `topspin racket`: fit the racket rebound laws to measured racket bounces and score them on a
// held-out split (issue 21); plan one return from a ball state to a target.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "topspin/io/json_number.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/planning/return_planner.h"
#include "topspin/physics/racket.h"

namespace topspin {
namespace cli {
namespace {

const char* kUsage =
    "usage: topspin racket fit --data DIR [--json FILE]\n"
    "       topspin racket plan --state X,Y,Z,VX,VY,VZ,WX,WY,WZ --target X,Y [--clearance M]\n"
    "                          [--law LAW] [--max-speed V] [--model MODEL]\n"
    "fit:  for every RUBBER_train.csv in DIR with a RUBBER_test.csv beside it (racket-bounce CSV:\n"
    "      spin_before_*, spin_after_*, v_in_*, v_out_* in the racket frame, normal +z), fits each\n"
    "      racket law (friction, speed_restitution, linear, constant = the baseline) on the train\n"
    "      split and prints the test split's outgoing velocity RMS [m/s] and spin RMS [rad/s].\n"
    "plan: plans the racket normal and velocity that return the ball state (table frame, at the\n"
    "      contact) to the target (x, y) on the opponent's half; LAW default friction.\n";

std::vector<double> numbers(const std::string& flag, const std::string& text, size_t n) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      throw UsageError("--" + flag + ": '" + item + "' is not a finite number");
    out.push_back(v);
  }
  if (out.size() != n)
    throw UsageError("--" + flag + " takes " + std::to_string(n) + " comma-separated numbers");
  return out;
}

int runFit(Args& a) {
  const std::string dir = a.required("data");
  const std::string json = a.str("json");
  a.finish();
  if (!std::filesystem::is_directory(dir)) throw UsageError("--data " + dir + " is not a folder");
  std::vector<std::string> rubbers;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::string suffix = "_train.csv";
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const std::string rubber = name.substr(0, name.size() - suffix.size());
      if (std::filesystem::exists(std::filesystem::path(dir) / (rubber + "_test.csv")))
        rubbers.push_back(rubber);
    }
  }
  std::sort(rubbers.begin(), rubbers.end());
  if (rubbers.empty()) throw UsageError("no RUBBER_train.csv with a RUBBER_test.csv in " + dir);
  std::ostringstream js;
  js << "{\"rubbers\": [";
  std::printf("| rubber | train / test | constant (baseline) v / w | friction v / w | "
              "speed_restitution v / w | linear v / w | best (chosen on train) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  int beaten = 0;
  for (size_t i = 0; i < rubbers.size(); ++i) {
    const std::string& r = rubbers[i];
    const auto train = rebound::readRacketBounces((std::filesystem::path(dir) / (r + "_train.csv")).string());
    const auto test = rebound::readRacketBounces((std::filesystem::path(dir) / (r + "_test.csv")).string());
    std::printf("| %s | %zu / %zu |", r.c_str(), train.size(), test.size());
    js << (i ? ", " : "") << "{\"rubber\": \"" << r << "\", \"laws\": {";
    double base_v = 0.0, best_train = 1e300, best_test_v = 0.0;
    std::string best;
    bool first = true;
    for (rebound::RacketLaw law : {rebound::RacketLaw::kConstant, rebound::RacketLaw::kFriction,
                                   rebound::RacketLaw::kSpeedRestitution, rebound::RacketLaw::kLinear}) {
      const rebound::RacketFit fit = rebound::fitRacketLaw(law, train);
      const rebound::RacketScore s = rebound::scoreRacket(fit.params, test);
      std::printf(" %.3f / %.1f |", s.velocity_rms, s.spin_rms);
      if (law == rebound::RacketLaw::kConstant) {
        base_v = s.velocity_rms;
      } else if (fit.train.velocity_rms < best_train) {
        best_train = fit.train.velocity_rms;
        best = rebound::toString(law);
        best_test_v = s.velocity_rms;
      }
      js << (first ? "" : ", ") << "\"" << rebound::toString(law) << "\": {\"velocity_rms_mps\": "
         << io::jsonNumber(s.velocity_rms) << ", \"spin_rms_radps\": " << io::jsonNumber(s.spin_rms)
         << ", \"parameters\": {";
      const auto names = rebound::parameterNames(law);
      const auto values = rebound::params(fit.params);
      for (size_t k = 0; k < names.size(); ++k)
        js << (k ? ", " : "") << "\"" << names[k] << "\": " << io::jsonNumber(values[k]);
      js << "}}";
      first = false;
    }
    if (best_test_v < base_v) ++beaten;
    std::printf(" %s %.3f (baseline %.3f) |\n", best.c_str(), best_test_v, base_v);
    js << "}, \"best\": \"" << best << "\"}";
  }
  js << "], \"rubbers_beating_baseline\": " << beaten << ", \"rubber_count\": " << rubbers.size()
     << "}\n";
  std::printf("\n%d of %zu rubbers: the best law (chosen on the train split) beats the constant "
              "baseline on the test split's outgoing velocity\n",
              beaten, rubbers.size());
  if (!json.empty()) io::writeFileAtomic(json, js.str());
  return 0;
}

int runPlan(Args& a) {
  const std::vector<double> s = numbers("state", a.required("state"), 9);
  const std::vector<double> t = numbers("target", a.required("target"), 2);
  const double clearance = a.num("clearance", 0.05, 0.0, 2.0);
  const std::string law = a.str("law", "friction");
  const double max_speed = a.num("max-speed", 10.0, 0.1, 40.0);
  const std::string model_name = a.str("model", "topspin");
  a.finish();
  planning::PlannerConfig config;
  if (!rebound::parseRacketLaw(law, &config.racket.law))
    throw UsageError("--law must be friction, speed_restitution, linear or constant");
  config.limits.max_speed = max_speed;
  physics::Model model;
  try {
    model = physics::loadModel(model_name);
  } catch (const physics::ModelError& e) {
    throw UsageError(e.what());
  }
  physics::BallState ball;
  ball.p = Eigen::Vector3d(s[0], s[1], s[2]);
  ball.v = Eigen::Vector3d(s[3], s[4], s[5]);
  ball.w = Eigen::Vector3d(s[6], s[7], s[8]);
  planning::ReturnTarget target;
  target.landing = Eigen::Vector2d(t[0], t[1]);
  target.net_clearance = clearance;
  const planning::ReturnPlanner planner(model, config);
  const Eigen::Matrix<double, 9, 9> cov = Eigen::Matrix<double, 9, 9>::Identity() * 1e-6;
  const planning::ReturnPlan plan = planner.plan(ball, cov, target);
  if (!plan.feasible) {
    std::cout << "no feasible return: " << plan.reason << "\n";
    return 1;
  }
  std::printf("racket normal %.4f %.4f %.4f, velocity %.3f %.3f %.3f m/s (|v| %.3f)\n",
              plan.racket.normal.x(), plan.racket.normal.y(), plan.racket.normal.z(),
              plan.racket.velocity.x(), plan.racket.velocity.y(), plan.racket.velocity.z(),
              plan.racket.velocity.norm());
  std::printf("ball out %.3f %.3f %.3f m/s, spin %.1f %.1f %.1f rad/s\n", plan.outgoing.v.x(),
              plan.outgoing.v.y(), plan.outgoing.v.z(), plan.outgoing.w.x(), plan.outgoing.w.y(),
              plan.outgoing.w.z());
  std::printf("lands at %.4f %.4f after %.3f s, %.3f m above the net top\n", plan.landing.x(),
              plan.landing.y(), plan.landing_time - ball.t, plan.net_height_above_top);
  return 0;
}

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  if (a.positional().size() != 1)
    throw UsageError("give one action: fit or plan (see topspin racket --help)");
  const std::string action = a.positional()[0];
  if (action == "fit") return runFit(a);
  if (action == "plan") return runPlan(a);
  throw UsageError("unknown action '" + action + "' (fit or plan)");
}

Registrar reg("racket", "racket rebound laws: fit to measured bounces, plan a return", run);

}  // namespace
}  // namespace cli
}  // namespace topspin
