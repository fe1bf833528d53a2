// `topspin bench playback --bag FILE`: scores the PredictedTrajectory messages recorded in a bag
// (launch/record.launch) against the BallObservation messages that came later in the same bag:
// position error against horizon and bounce-point error against lead time (issue 8).
#include <cstdio>
#include <iostream>

#include "bag_input.h"
#include "bench.h"
#include "topspin/io/input_flaws.h"
#include "topspin/io/output_guard.h"
#include "topspin/io/printable.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/eval/playback_score.h"

#ifdef TOPSPIN_WITH_ROS
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <topspin/PredictedTrajectory.h>
#endif

namespace topspin {
namespace cli {
namespace {

const char* kUsage =
    "usage: topspin bench playback --bag FILE [options]\n"
    "Scores each recorded prediction against the observations later in the bag.\n"
    "  --bag FILE                  a bag from launch/record.launch (required)\n"
    "  --observation-topic T       BallObservation topic (default /topspin/observation)\n"
    "  --prediction-topic T        PredictedTrajectory topic (default /topspin/prediction)\n"
    "  --model M                   preset or YAML; only its ball radius and table are used to\n"
    "                              find the measured bounces (default topspin)\n"
    "  --max-gap S                 an observation pause longer than this ends a flight (0.05)\n"
    "  --min-observed N            score only predictions made from at least N observations\n"
    "                              of their flight (default 0: all)\n"
    "  --json FILE                 also write the figures as JSON ('-' for stdout)\n"
    "  --strict                    the first flawed message is an error (exit 2); by default\n"
    "                              it is dropped, named on stderr and counted in the JSON\n"
    "                              (input_flaws)\n"
    "  --setup S                   the lab's table and net (as in predict): ittf (default) |\n"
    "                              no_net | FILE.yaml (its table decides which measured\n"
    "                              bounces count as table bounces)\n";

#ifdef TOPSPIN_WITH_ROS
/// The PredictedTrajectory messages on `topic`, in bag order.
std::vector<eval::RecordedPrediction> readPredictions(const std::string& path,
                                                      const std::string& topic, bool strict,
                                                      io::InputFlaws* flaws) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw UsageError(path + ": cannot read the bag: " + io::printable(e.what(), 160));
  }
  rosbag::View all(bag);
  bool found = false;
  for (const rosbag::ConnectionInfo* c : all.getConnections())
    if (c->topic == topic) {
      found = true;
      if (c->datatype != "topspin/PredictedTrajectory")
        throw UsageError(path + ": topic " + topic + " carries " + c->datatype +
                         ", not topspin/PredictedTrajectory");
    }
  if (!found) throw UsageError(path + ": no topic " + topic + " in the bag");
  std::vector<eval::RecordedPrediction> out;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  long index = 0;
  for (const rosbag::MessageInstance& m : view) {
    ++index;
    const std::string where = path + ": message " + std::to_string(index) + " on " + topic;
    auto bad = [&](const std::string& why) {
      if (strict) throw UsageError(where + ": " + why);
      flaws->dropSample(where, "", why);
    };
    boost::shared_ptr<topspin::PredictedTrajectory> msg;
    try {
      msg = m.instantiate<topspin::PredictedTrajectory>();
    } catch (const std::exception& e) {
      bad(std::string("cannot be read: ") + io::printable(e.what()));
      continue;
    }
    if (!msg) {
      bad("is not a topspin/PredictedTrajectory");
      continue;
    }
    eval::RecordedPrediction p;
    p.t_start = msg->header.stamp.toSec();
    std::string why;
    if (msg->times.size() != msg->positions.size())
      why = "times and positions differ in length";
    for (size_t i = 0; why.empty() && i < msg->times.size(); ++i) {
      const double t = msg->times[i].toSec();
      const Eigen::Vector3d q(msg->positions[i].x, msg->positions[i].y, msg->positions[i].z);
      if (!q.allFinite())
        why = "position " + std::to_string(i) + " is not finite";
      else if (!p.times.empty() && t <= p.times.back())
        why = "time " + std::to_string(i) + " is not after the previous one";
      p.times.push_back(t);
      p.positions.push_back(q);
    }
    p.has_bounce = msg->has_bounce;
    p.t_bounce = msg->bounce.header.stamp.toSec();
    p.bounce_p = Eigen::Vector3d(msg->bounce.position.x, msg->bounce.position.y,
                                 msg->bounce.position.z);
    if (why.empty() && p.has_bounce && !p.bounce_p.allFinite()) why = "bounce is not finite";
    if (!why.empty()) {
      bad(why);
      continue;
    }
    out.push_back(std::move(p));
  }
  bag.close();
  return out;
}
#endif

int run(const std::vector<std::string>& argv) {
  Args a(argv, kUsage);
  if (a.help()) return 0;
  const std::string bag = a.required("bag");
  const std::string obs_topic = a.str("observation-topic", "/topspin/observation");
  const std::string pred_topic = a.str("prediction-topic", "/topspin/prediction");
  const std::string model_name = a.str("model", "topspin");
  const double max_gap = a.num("max-gap", 0.05, 1e-3, 10.0);
  const int min_observed = a.integer("min-observed", 0, 0, 100000);
  const std::string json = a.str("json");
  const bool strict = a.flag("strict");
  const physics::Setup setup = setupFlag(&a);
  a.finish();
  try {
    io::checkOutputs({{"--bag", bag}, {"--model", model_name}},
                     {{"--json", json == "-" ? std::string() : json}});
  } catch (const io::OutputError& e) {
    throw UsageError(e.what());
  }
#ifdef TOPSPIN_WITH_ROS
  physics::Model model;
  try {
    model = physics::loadModel(model_name);
  } catch (const std::exception& e) {
    throw UsageError(std::string("--model: ") + e.what());
  }
  model = onSetup(model, setup);
  io::InputFlaws flaws;
  const std::vector<io::Trajectory> obs = readBagObservations(bag, obs_topic, strict, &flaws);
  if (obs.empty()) throw UsageError(bag + ": no usable observation on " + obs_topic);
  const std::vector<eval::RecordedPrediction> preds =
      readPredictions(bag, pred_topic, strict, &flaws);
  if (preds.empty()) throw UsageError(bag + ": no usable prediction on " + pred_topic);
  eval::PlaybackScoreOptions opt;
  opt.segment.max_gap = max_gap;
  opt.min_observed = min_observed;
  const eval::PlaybackScore s = eval::scorePlayback(obs[0], preds, model, opt);
  flaws.print(stderr, "bench playback");
  if (!flaws.empty()) std::fprintf(stderr, "bench playback: %s\n", flaws.summary().c_str());
  std::cout << "bench playback: " << bag << " (" << pred_topic << " against " << obs_topic
            << ")\n"
            << s.table();
  const std::string json_text = io::insertJsonKey(s.toJson(), "input_flaws", flaws.json());
  if (json == "-") {
    std::cout << json_text;
  } else if (!json.empty()) {
    io::writeFileAtomic(json, json_text);
    std::cout << "wrote " << json << "\n";
  }
  if (s.scored == 0) {
    std::fprintf(stderr, "bench playback: no prediction could be scored (no later observation "
                         "in the same flight)\n");
    return 1;
  }
  return 0;
#else
  (void)max_gap;
  (void)min_observed;
  (void)strict;
  throw UsageError(bag + ": this build has no ROS, so it cannot read bags");
#endif
}

BenchRegistrar reg("playback", "recorded predictions vs what the bag shows later (issue 8)",
                   run);

}  // namespace
}  // namespace cli
}  // namespace topspin
