// The demo's closed loop for return planning (sim/return_score.h): the simulator's executor
// runs the planned command on the true ball and it lands where planned, a command with another
// face normal lands elsewhere (the landing is the executed command's, not the plan's), a
// command planned too late for the robot to act is not used; the scorer scores the executions
// and the JSON keys of the demo contract are present (null without data).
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

/// Executes the command for `hit` and scores it.
void executeAndScore(sim::ReturnExecutor* ex, sim::ReturnScorer* scorer,
                     const sim::ReturnCommandRecord& c, const physics::BallState& hit) {
  ex->addCommand(c);
  scorer->addCommand(c);
  EXPECT_TRUE(scorer->addExecution(ex->executeAtHit(hit)));
}

}  // namespace

TEST(ReturnScore, ExecutedCommandLandsOnTheTarget) {
  sim::ReturnExecutor ex(physics::preset("topspin"), rebound::RacketParams{});
  sim::ReturnScorer scorer;
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 5; ++i) {
    const physics::BallState hit = trueHit(10.0 * (i + 1));
    const Eigen::Vector2d target(0.3 + 0.9 * U(rng), -0.5 + U(rng));
    executeAndScore(&ex, &scorer, commandFor(hit, hit.t - 0.2, target), hit);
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

TEST(ReturnScore, TheLandingIsTheExecutedCommands) {
  // The same plan with its face normal tilted (by a drawn, seeded angle of 3-6 degrees) lands
  // centimetres away: the executor flies what it is told, not what the plan expects.
  sim::ReturnExecutor ex(physics::preset("topspin"), rebound::RacketParams{});
  std::mt19937 rng(78);
  std::uniform_real_distribution<double> U(0, 1);
  const physics::BallState hit = trueHit(3.0);
  sim::ReturnCommandRecord c = commandFor(hit, hit.t - 0.2, Eigen::Vector2d(0.8, 0.1));
  Eigen::Vector2d right, wrong;
  ASSERT_TRUE(ex.execute(hit, c.racket, &right));
  EXPECT_LT((right - c.target).norm(), 0.005);
  const double tilt = (3.0 + 3.0 * U(rng)) * M_PI / 180;
  c.racket = rebound::perturbRacket(c.racket, U(rng) < 0.5 ? tilt : -tilt, 0.0, Eigen::Vector3d::Zero());
  ex.addCommand(c);
  const sim::ReturnExecution e = ex.executeAtHit(hit);
  ASSERT_TRUE(e.commanded && e.feasible);
  if (e.landed) {
    EXPECT_GT((e.landing - c.target).norm(), 0.05);
  }
  EXPECT_DOUBLE_EQ(e.command_stamp, c.planned_at);
}

TEST(ReturnScore, LateCommandsAreNotExecuted) {
  sim::ReturnExecutionConfig config;
  config.lead = 0.1;
  sim::ReturnExecutor ex(physics::preset("topspin"), rebound::RacketParams{}, config);
  sim::ReturnScorer scorer;
  const physics::BallState hit = trueHit(5.0);
  executeAndScore(&ex, &scorer, commandFor(hit, hit.t - 0.05, Eigen::Vector2d(0.8, 0.0)), hit);
  EXPECT_EQ(scorer.summary().shots, 1);
  EXPECT_EQ(scorer.summary().commanded, 0);
  EXPECT_NE(scorer.summary().jsonFields().find("\"return_landing_error_median_m\": null"),
            std::string::npos);
}

TEST(ReturnScore, ExecutionNoiseSpreadsTheLanding) {
  sim::ReturnExecutionConfig config;
  config.angle_sigma = 0.02;
  config.speed_sigma = 0.1;
  sim::ReturnExecutor ex(physics::preset("topspin"), rebound::RacketParams{}, config);
  sim::ReturnScorer scorer;
  for (int i = 0; i < 20; ++i) {
    const physics::BallState hit = trueHit(10.0 * (i + 1));
    executeAndScore(&ex, &scorer, commandFor(hit, hit.t - 0.2, Eigen::Vector2d(0.8, 0.2)), hit);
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

TEST(ReturnScore, BadExecutionConfigIsRefused) {
  sim::ReturnExecutionConfig config;
  config.angle_sigma = NAN;
  EXPECT_FALSE(sim::validate(config).empty());
  EXPECT_THROW(sim::ReturnExecutor(physics::preset("topspin"), rebound::RacketParams{}, config),
               std::invalid_argument);
  config = sim::ReturnExecutionConfig{};
  config.match_window = 0.0;
  EXPECT_NE(sim::validate(config).find("match_window"), std::string::npos);
}

TEST(ReturnScore, AnExecutionOfAnUnknownCommandIsCountedNotScored) {
  sim::ReturnScorer scorer;
  sim::ReturnExecution e;
  e.hit_time = 1.0;
  e.commanded = e.feasible = e.landed = true;
  e.command_stamp = 0.8;
  e.landing = Eigen::Vector2d(0.8, 0.0);
  EXPECT_FALSE(scorer.addExecution(e));
  EXPECT_EQ(scorer.summary().landed, 1);
  EXPECT_TRUE(scorer.summary().landing_errors.empty());
}
