// `topspin bench bounce`: the prediction filter (BallEkf, as TrajectoryPrediction runs it) through
// table bounces on simulated shots, with and without bounce hypotheses, in a world that may
// differ from the filter's model (sim/filter_bounce_score.h).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

#include "bench.h"
#include "topspin/sim/effects.h"
#include "topspin/eval/filter_bounce_score.h"

namespace topspin {
namespace cli {
namespace {

const char* kUsage =
    "usage: topspin bench bounce [options]\n"
    "The prediction filter (EKF, spin as state, the TrajectoryPrediction defaults) through the\n"
    "table bounces of simulated shots (the demo scene by default): gated observations and\n"
    "restarts in the frames after each contact, bounces kept by a hypothesis, and the error of\n"
    "the filter's state (extended to each frame) against the truth; with bounce hypotheses off\n"
    "and on.\n"
    "  --shots N               shots (default 200)\n"
    "  --seed S                random seed (default 1)\n"
    "  --world M               the world's model (preset or YAML; default topspin)\n"
    "  --effects SPEC          effects on the world, e.g. restitution_speed_dependence=0.05,\n"
    "                          table_offset=0.01 (sim::parseEffects)\n"
    "  --model M               the filter's model (default topspin)\n"
    "  --rate HZ               camera rate (default 150)\n"
    "  --noise M               position noise sigma per axis [m] (default 0.002)\n"
    "  --outliers P            gross outlier probability (default 0)\n"
    "  --speed-min/--speed-max launch speed [m/s] (default 4..9, the demo's)\n"
    "  --spin-max W            spin magnitude up to W [rad/s] (default 300, the demo's)\n"
    "  --serve-fraction F      share of serves (two bounces; default 0)\n"
    "  --frames K              frames scored after each contact (default 10)\n"
    "  --only off|on           run one configuration\n"
    "  --min-gated K           gated observations before a hypothesis is tested (default: the\n"
    "                          filter's, EkfConfig::hypothesis_min_gated)\n"
    "  --velocity-sigma S      rebound-model error under a hypothesis [m/s] (default: the filter's)\n"
    "  --contact-sigma S       σ of the contact height under a hypothesis [m] (default: the filter's)\n"
    "  --json FILE             write {\"off\": {...}, \"on\": {...}}\n";

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  sim::ShotConfig shots;
  shots.shots = a.integer("shots", 200, 1, 100000);
  shots.seed = static_cast<std::uint64_t>(a.integer("seed", 1, 0, 2147483647));
  shots.speed_min = a.num("speed-min", 4.0, 0.5, 40);
  shots.speed_max = a.num("speed-max", 9.0, 0.5, 40);
  shots.spin_min = 0.0;
  shots.spin_max = a.num("spin-max", 300.0, 0, 2000);
  shots.serve_fraction = a.num("serve-fraction", 0.0, 0, 1);
  sim::MeasurementConfig meas;
  meas.rate_hz = a.num("rate", 150.0, 1, 10000);
  meas.noise_sigma = a.num("noise", 0.002, 1e-5, 0.1);
  meas.outlier_prob = a.num("outliers", 0.0, 0, 0.99);
  const std::string world_name = a.str("world", "topspin");
  const std::string model_name = a.str("model", "topspin");
  const std::string effects = a.str("effects");
  const int frames = a.integer("frames", 10, 1, 100);
  const std::string only = a.str("only");
  const estimation::EkfConfig defaults;
  const int min_gated = a.integer("min-gated", defaults.hypothesis_min_gated, 1, 100);
  const double velocity_sigma =
      a.num("velocity-sigma", defaults.hypothesis_velocity_sigma, 0.01, 10.0);
  const double contact_sigma =
      a.num("contact-sigma", defaults.hypothesis_contact_sigma, 1e-4, 1.0);
  const std::string json = a.str("json");
  a.finish();
  if (!only.empty() && only != "off" && only != "on")
    throw UsageError("--only must be off or on, not '" + only + "'");
  for (const std::string& e : {sim::validate(shots), sim::validate(meas)})
    if (!e.empty()) throw UsageError(e);
  physics::Model world, model;
  try {
    world = physics::loadModel(world_name);
    model = physics::loadModel(model_name);
  } catch (const physics::ModelError& e) {
    throw UsageError(e.what());
  }
  try {
    for (const auto& e : sim::parseEffects(effects)) sim::applyEffect(&world, e.first, e.second);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const std::string err = physics::validate(world);
  if (!err.empty()) throw UsageError("the world with effects is invalid: " + err);
  const std::vector<sim::SimulatedShot> sims = sim::simulate(shots, meas, world);
  std::printf("world %s%s%s, filter model %s, %d shots, %.0f Hz, noise %.1f mm\n",
              world.name.c_str(), effects.empty() ? "" : " + ", effects.c_str(),
              model.name.c_str(), shots.shots, meas.rate_hz, 1e3 * meas.noise_sigma);
  std::string out = "{";
  for (const bool on : {false, true}) {
    if (!only.empty() && (only == "on") != on) continue;
    eval::FilterBounceConfig c;
    c.ekf.spin_as_state = true;  // TrajectoryPrediction's default (config/prediction.yaml)
    c.ekf.bounce_hypotheses = on;
    c.ekf.hypothesis_min_gated = min_gated;
    c.ekf.hypothesis_velocity_sigma = velocity_sigma;
    c.ekf.hypothesis_contact_sigma = contact_sigma;
    c.noise_sigma = meas.noise_sigma;
    c.frames_after = frames;
    c.error_frame = std::min(5, frames);
    const auto t0 = std::chrono::steady_clock::now();
    const eval::FilterBounceSummary s = eval::scoreFilterBounces(sims, world, model, c);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("\nbounce hypotheses %s (filter and scoring: %.1f us per observation, wall)\n%s",
                on ? "on" : "off", 1e6 * wall / std::max(1, s.observations), s.table().c_str());
    if (out.size() > 1) out += ",\n";
    out += std::string("\"") + (on ? "on" : "off") + "\": " + s.json();
  }
  out += "}\n";
  if (!json.empty()) {
    std::ofstream f(json);
    if (!f) throw UsageError("cannot write --json " + json);
    f << out;
  }
  return 0;
}

BenchRegistrar reg("bounce", "the prediction filter through bounces: gating, restarts, error after",
                   run);

}  // namespace
}  // namespace cli
}  // namespace topspin
