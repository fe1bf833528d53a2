// The demo's closed loop for return planning (sim/return_score.h): a planned command executed
// on the true ball lands where planned; a command planned too late for the robot to act is not
// used; the JSON keys of the demo contract are present (null without data).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include <random>

#include "topspin/physics/model.h"
#include "topspin/planning/return_planner.h"
#include "topspin/sim/return_score.h"

using namespace topspin;

namespace {

physics::BallState trueHit(double t) {
  physics::BallState h;
  h.t = t;
  h.p = Eigen::Vector3d(-1.37, 0.1, 0.25);
  h.v = Eigen::Vector3d(-5.0, -0.2, 0.5);
  h.w = Eigen::Vector3d(0, 80, 10);
  return h;
}

sim::ReturnCommandRecord commandFor(const physics::BallState& hit, double planned_at,
                                    const Eigen::Vector2d& target) {
  const planning::ReturnPlanner planner(physics::preset("topspin"));
  planning::ReturnTarget tgt;
  tgt.landing = target;
  const planning::ReturnPlan p =
      planner.plan(hit, Eigen::Matrix<double, 9, 9>::Identity() * 1e-6, tgt);
  EXPECT_TRUE(p.feasible) << p.reason;
  sim::ReturnCommandRecord c;
  c.planned_at = planned_at;
  c.hit_time = hit.t;
  c.feasible = p.feasible;
  c.racket = p.racket;
  c.target = target;
  c.expected = p.landing;
  c.covariance = p.landing_covariance;
  c.plan_time = 1e-3;
  return c;
}

}  // namespace

TEST(ReturnScore, ExecutedCommandLandsOnTheTarget) {
  sim::ReturnScorer scorer(physics::preset("topspin"), rebound::RacketParams{});
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 5; ++i) {
    const physics::BallState hit = trueHit(10.0 * (i + 1));
    const Eigen::Vector2d target(0.3 + 0.9 * U(rng), -0.5 + U(rng));
    scorer.addCommand(commandFor(hit, hit.t - 0.2, target));
    scorer.addTrueHit(hit);
  }
  const sim::ReturnScoreSummary& s = scorer.summary();
  EXPECT_EQ(s.shots, 5);
  EXPECT_EQ(s.feasible, 5);
  ASSERT_EQ(s.landed, 5);
  for (double e : s.landing_errors) EXPECT_LT(e, 0.005);  // the world is the planner's model
  // The table lists every landed shot's error (mm), in the order of the hits.
  const std::string table = s.table();
  const size_t at = table.find("landing error per shot [mm]:");
  ASSERT_NE(at, std::string::npos) << table;
  const std::string line = table.substr(at, table.find('\n', at) - at);
  EXPECT_EQ(std::count(line.begin(), line.end(), ' '), 4 + 5) << line;
}

TEST(ReturnScore, LateCommandsAreNotExecuted) {
  sim::ReturnScoreConfig config;
  config.lead = 0.1;
  sim::ReturnScorer scorer(physics::preset("topspin"), rebound::RacketParams{}, config);
  const physics::BallState hit = trueHit(5.0);
  scorer.addCommand(commandFor(hit, hit.t - 0.05, Eigen::Vector2d(0.8, 0.0)));  // too late
  scorer.addTrueHit(hit);
  EXPECT_EQ(scorer.summary().shots, 1);
  EXPECT_EQ(scorer.summary().commanded, 0);
  EXPECT_NE(scorer.summary().jsonFields().find("\"return_landing_error_median_m\": null"),
            std::string::npos);
}

TEST(ReturnScore, ExecutionNoiseSpreadsTheLanding) {
  sim::ReturnScoreConfig config;
  config.angle_sigma = 0.02;
  config.speed_sigma = 0.1;
  sim::ReturnScorer scorer(physics::preset("topspin"), rebound::RacketParams{}, config);
  for (int i = 0; i < 20; ++i) {
    const physics::BallState hit = trueHit(10.0 * (i + 1));
    scorer.addCommand(commandFor(hit, hit.t - 0.2, Eigen::Vector2d(0.8, 0.2)));
    scorer.addTrueHit(hit);
  }
  const auto& s = scorer.summary();
  ASSERT_GT(s.landed, 15);
  double mean = 0;
  for (double e : s.landing_errors) mean += e / s.landing_errors.size();
  EXPECT_GT(mean, 0.01);  // 20 mrad of face error moves a 3 m return by centimetres
  const std::string json = s.jsonFields();
  for (const char* key : {"return_landing_error_median_m", "return_landing_error_p90_m",
                          "returns_feasible", "plan_time_p99_s"})
    EXPECT_NE(json.find(key), std::string::npos) << key;
}
