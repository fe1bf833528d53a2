// Return planning (planning/return_planner.h): seeded random incoming balls and targets on the
// far half; the planned racket command, flown through the racket law and the flight model,
// lands on the target, and the planner's landing covariance is honest (NEES).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"
#include "topspin/planning/return_planner.h"

using namespace topspin;

namespace {

struct Shot {
  physics::BallState ball;
  planning::ReturnTarget target;
};

/// A ball arriving at the robot's end (flying toward -x) and a target on the far half.
Shot randomShot(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  Shot s;
  s.ball.t = 0.0;
  s.ball.p = Eigen::Vector3d(-1.45 - 0.25 * U(rng), -0.5 + U(rng), 0.12 + 0.3 * U(rng));
  s.ball.v = Eigen::Vector3d(-3 - 4 * U(rng), -0.8 + 1.6 * U(rng), -1.0 + 2.5 * U(rng));
  s.ball.w = Eigen::Vector3d(-150 + 300 * U(rng), -150 + 300 * U(rng), -80 + 160 * U(rng));
  s.target.landing = Eigen::Vector2d(0.3 + 0.9 * U(rng), -0.6 + 1.2 * U(rng));
  s.target.net_clearance = 0.05;
  return s;
}

Eigen::Vector2d flyCommand(const physics::Model& model, const rebound::RacketParams& racket,
                           const physics::BallState& ball, const rebound::RacketPose& pose,
                           bool* on_table) {
  const rebound::ReboundResult r = rebound::racketRebound(racket, ball.v, ball.w, pose);
  physics::BallState out = ball;
  out.v = r.v;
  out.w = r.w;
  physics::FlyOptions opt;
  opt.dt = 0.002;
  opt.max_bounces = 1;
  opt.hit_plane.enabled = false;
  opt.record = false;
  const physics::FlightResult f = physics::Propagator(model).fly(out, opt);
  *on_table = !f.events.empty() && f.events.front().type == physics::EventType::kTableBounce;
  return *on_table ? Eigen::Vector2d(f.events.front().before.p.head<2>()) : Eigen::Vector2d::Zero();
}

/// `ball` with an error drawn from N(0, L Lᵀ) over (p, v, ω).
physics::BallState drawBall(const physics::BallState& ball, const Eigen::Matrix<double, 9, 9>& L,
                            std::mt19937& rng) {
  std::normal_distribution<double> N(0, 1);
  Eigen::Matrix<double, 9, 1> z;
  for (int j = 0; j < 9; ++j) z[j] = N(rng);
  const Eigen::Matrix<double, 9, 1> d = L * z;
  physics::BallState b = ball;
  b.p += d.segment<3>(0);
  b.v += d.segment<3>(3);
  b.w += d.segment<3>(6);
  return b;
}

Eigen::Matrix<double, 9, 9> ballCovariance() {
  Eigen::Matrix<double, 9, 1> sd;
  sd << 0.004, 0.004, 0.004, 0.05, 0.05, 0.05, 8, 8, 8;
  return sd.array().square().matrix().asDiagonal();
}

}  // namespace

TEST(ReturnPlanner, ReturnsLandOnRandomTargets) {
  const physics::Model model = physics::preset("topspin");
  planning::PlannerConfig config;
  config.racket.restitution = 0.85;
  config.racket.friction = 0.3;
  const planning::ReturnPlanner planner(model, config);
  std::mt19937 rng(2101);
  std::vector<double> errors;
  int feasible = 0, n = 60;
  for (int i = 0; i < n; ++i) {
    const Shot s = randomShot(rng);
    const planning::ReturnPlan plan = planner.plan(s.ball, ballCovariance(), s.target);
    if (!plan.feasible) {
      ADD_FAILURE() << "shot " << i << " infeasible: " << plan.reason;
      continue;
    }
    ++feasible;
    EXPECT_NEAR(plan.racket.normal.norm(), 1.0, 1e-9);
    EXPECT_LE(plan.racket.velocity.norm(), config.limits.max_speed);
    EXPECT_GE(plan.net_height_above_top, s.target.net_clearance - 1e-6);
    bool on_table = false;
    // Flown independently (finer step, the real table and net): where the command sends it.
    const Eigen::Vector2d landing = flyCommand(model, planner.config().racket, s.ball,
                                               plan.racket, &on_table);
    ASSERT_TRUE(on_table) << "shot " << i;
    errors.push_back((landing - s.target.landing).norm());
  }
  ASSERT_GE(feasible, n - 1);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p90 = errors[errors.size() * 9 / 10];
  RecordProperty("landing_error_median_mm", std::to_string(median * 1e3));
  EXPECT_LT(median, 0.05);  // issue target: 5 cm (racket noise off)
  EXPECT_LT(p90, 0.05);
}

TEST(ReturnPlanner, LandingSpreadIsHonest) {
  // Ball state errors drawn from the covariance the planner was given: the landing scatter
  // matches the planner's landing covariance (NEES of a 2-D Gaussian: mean 2, 95 % below 5.99).
  const physics::Model model = physics::preset("topspin");
  const planning::ReturnPlanner planner(model, planning::PlannerConfig{});
  std::mt19937 rng(2102);
  const Eigen::Matrix<double, 9, 9> P = ballCovariance();
  const Eigen::Matrix<double, 9, 9> L = P.llt().matrixL();
  double nees_sum = 0.0;
  int inside = 0, samples = 0;
  for (int i = 0; i < 12; ++i) {
    const Shot s = randomShot(rng);
    const planning::ReturnPlan plan = planner.plan(s.ball, P, s.target);
    ASSERT_TRUE(plan.feasible) << plan.reason;
    const Eigen::Matrix2d Pinv = plan.landing_covariance.inverse();
    for (int k = 0; k < 40; ++k) {
      const physics::BallState b = drawBall(s.ball, L, rng);
      bool on_table = false;
      const Eigen::Vector2d landing = flyCommand(model, planner.config().racket, b, plan.racket,
                                                 &on_table);
      if (!on_table) continue;
      const Eigen::Vector2d e = landing - plan.landing;
      const double nees = e.dot(Pinv * e);
      nees_sum += nees;
      inside += nees < 5.991;
      ++samples;
    }
  }
  ASSERT_GT(samples, 400);
  const double mean = nees_sum / samples;
  const double share = static_cast<double>(inside) / samples;
  RecordProperty("nees_mean", std::to_string(mean));
  EXPECT_GT(mean, 1.5);
  EXPECT_LT(mean, 2.6);
  EXPECT_GT(share, 0.91);
  EXPECT_LT(share, 0.985);
}

TEST(ReturnPlanner, LandingSpreadIsHonestWithRacketNoise) {
  // Racket execution error on (rebound::perturbRacket, the scorer's model) as well as the ball
  // state error: the sizes are drawn (seeded), the planner is told them, and the landing
  // scatter of the executed commands matches its landing covariance. NEES of a 2-D Gaussian:
  // over ~480 samples the mean lies in [1.76, 2.24] at 99 % and 95 % fall below 5.99; the
  // bounds below leave room for the linearisation (J Σ Jᵀ) of a nonlinear flight.
  const physics::Model model = physics::preset("topspin");
  std::mt19937 rng(2104);
  std::uniform_real_distribution<double> U(0, 1);
  planning::PlannerConfig config;
  config.racket_angle_sigma = 0.005 + 0.015 * U(rng);  // 0.3-1.1 degrees
  config.racket_speed_sigma = 0.02 + 0.08 * U(rng);    // 2-10 cm/s
  const planning::ReturnPlanner planner(model, config);
  std::normal_distribution<double> N(0, 1);
  const Eigen::Matrix<double, 9, 9> P = ballCovariance();
  const Eigen::Matrix<double, 9, 9> L = P.llt().matrixL();
  double nees_sum = 0.0, nees_ball_only = 0.0;
  int inside = 0, samples = 0;
  const planning::ReturnPlanner ball_only(model, planning::PlannerConfig{});
  for (int i = 0; i < 12; ++i) {
    const Shot s = randomShot(rng);
    const planning::ReturnPlan plan = planner.plan(s.ball, P, s.target);
    ASSERT_TRUE(plan.feasible) << plan.reason;
    const planning::ReturnPlan plan0 = ball_only.plan(s.ball, P, s.target);
    ASSERT_TRUE(plan0.feasible) << plan0.reason;
    // The execution error widens the spread: the covariance says so.
    EXPECT_GT(plan.landing_covariance.trace(), plan0.landing_covariance.trace());
    const Eigen::Matrix2d Pinv = plan.landing_covariance.inverse();
    const Eigen::Matrix2d P0inv = plan0.landing_covariance.inverse();
    for (int k = 0; k < 40; ++k) {
      const physics::BallState b = drawBall(s.ball, L, rng);
      const double a1 = config.racket_angle_sigma * N(rng), a2 = config.racket_angle_sigma * N(rng);
      const Eigen::Vector3d dv = config.racket_speed_sigma * Eigen::Vector3d(N(rng), N(rng), N(rng));
      const rebound::RacketPose executed = rebound::perturbRacket(plan.racket, a1, a2, dv);
      bool on_table = false;
      const Eigen::Vector2d landing = flyCommand(model, planner.config().racket, b, executed,
                                                 &on_table);
      if (!on_table) continue;
      const Eigen::Vector2d e = landing - plan.landing;
      const double nees = e.dot(Pinv * e);
      nees_sum += nees;
      nees_ball_only += e.dot(P0inv * e);
      inside += nees < 5.991;
      ++samples;
    }
  }
  ASSERT_GT(samples, 400);
  const double mean = nees_sum / samples;
  const double share = static_cast<double>(inside) / samples;
  RecordProperty("nees_mean", std::to_string(mean));
  RecordProperty("nees_mean_ball_only", std::to_string(nees_ball_only / samples));
  EXPECT_GT(mean, 1.6);
  EXPECT_LT(mean, 2.5);
  EXPECT_GT(share, 0.91);
  EXPECT_LT(share, 0.985);
  // Without the execution error in the covariance the same scatter is overconfident.
  EXPECT_GT(nees_ball_only / samples, 2.5) << "the racket noise drawn is too small to matter";
}

TEST(RacketExecution, PerturbationTiltsTheFaceByTheGivenAngles) {
  rebound::RacketPose r;
  r.normal = Eigen::Vector3d(0.9, 0.1, 0.3).normalized();
  r.velocity = Eigen::Vector3d(2.0, 0.1, 0.5);
  const Eigen::Vector3d dv(0.01, -0.02, 0.03);
  const rebound::RacketPose p = rebound::perturbRacket(r, 0.02, 0.0, dv);
  EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
  EXPECT_NEAR(std::acos(p.normal.dot(r.normal)), 0.02, 1e-9);
  EXPECT_NEAR((p.velocity - r.velocity - dv).norm(), 0.0, 1e-15);
  // Two small tilts about orthogonal tangents add in quadrature.
  const rebound::RacketPose q = rebound::perturbRacket(r, 0.003, 0.004, Eigen::Vector3d::Zero());
  EXPECT_NEAR(std::acos(q.normal.dot(r.normal)), 0.005, 1e-6);
  const rebound::RacketPose same = rebound::perturbRacket(r, 0.0, 0.0, Eigen::Vector3d::Zero());
  EXPECT_NEAR((same.normal - r.normal).norm(), 0.0, 1e-15);
}

TEST(ReturnPlanner, SaysWhyWhenNoReturnExists) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937 rng(2103);
  const Shot s = randomShot(rng);
  planning::PlannerConfig slow;
  slow.limits.max_speed = 0.3;  // a racket that can barely move
  planning::ReturnPlan plan = planning::ReturnPlanner(model, slow).plan(s.ball, ballCovariance(), s.target);
  EXPECT_FALSE(plan.feasible);
  EXPECT_FALSE(plan.reason.empty());

  const planning::ReturnPlanner planner(model);
  planning::ReturnTarget own_half = s.target;
  own_half.landing.x() = -0.5;
  plan = planner.plan(s.ball, ballCovariance(), own_half);
  EXPECT_FALSE(plan.feasible);
  EXPECT_NE(plan.reason.find("opponent's half"), std::string::npos) << plan.reason;

  physics::BallState bad = s.ball;
  bad.v.x() = NAN;
  plan = planner.plan(bad, ballCovariance(), s.target);
  EXPECT_FALSE(plan.feasible);
  EXPECT_NE(plan.reason.find("not finite"), std::string::npos) << plan.reason;

  planning::PlannerConfig nan_config;
  nan_config.limits.max_tilt = NAN;
  EXPECT_THROW(planning::ReturnPlanner(model, nan_config), std::invalid_argument);
}

TEST(ReturnPlanner, PlanCostsFewReturnFlights) {
  // The plan's work is its return flights (~5 us each): the square (α, β, s_n) solve keeps the
  // tail short (issue 21: <= 1 ms per plan at p99; the 5-unknown solve it replaced needed
  // ~270 flights at p99 on these shots).
  const physics::Model model = physics::preset("topspin");
  const planning::ReturnPlanner planner(model);
  std::mt19937 rng(2105);
  std::vector<int> flights;
  int feasible = 0;
  for (int i = 0; i < 100; ++i) {
    const Shot s = randomShot(rng);
    const planning::ReturnPlan plan = planner.plan(s.ball, ballCovariance(), s.target);
    feasible += plan.feasible;
    flights.push_back(plan.flights);
  }
  std::sort(flights.begin(), flights.end());
  RecordProperty("flights_p50", flights[50]);
  RecordProperty("flights_p99", flights[99 * flights.size() / 100]);
  EXPECT_GE(feasible, 97);
  EXPECT_LE(flights[50], 50);
  EXPECT_LE(flights[99 * flights.size() / 100], 130);
}

TEST(ReturnPlanner, MeetsASpinRequest) {
  // A spin request is a least-squares problem in all 5 unknowns: ask for the outgoing spin of
  // a command with a tangential face speed (drawn, seeded) and the plan's spin comes closer to it
  // than the plan without the request, still landing on the target.
  const physics::Model model = physics::preset("topspin");
  const planning::ReturnPlanner planner(model);
  std::mt19937 rng(2106);
  std::uniform_real_distribution<double> U(-1, 1);
  int tried = 0;
  for (int i = 0; i < 6; ++i) {
    Shot s = randomShot(rng);
    const planning::ReturnPlan plain = planner.plan(s.ball, ballCovariance(), s.target);
    if (!plain.feasible) continue;
    // The same normal with a tangential push of up to 2 m/s: another outgoing spin.
    Eigen::Vector3d t = Eigen::Vector3d(U(rng), U(rng), U(rng)).cross(plain.racket.normal);
    t = t.normalized() * (1.0 + U(rng));
    const rebound::ReboundResult pushed = rebound::racketRebound(
        planner.config().racket, s.ball.v, s.ball.w,
        rebound::RacketPose{plain.racket.normal, plain.racket.velocity + t});
    s.target.has_spin = true;
    s.target.spin = pushed.w;
    const planning::ReturnPlan spun = planner.plan(s.ball, ballCovariance(), s.target);
    ASSERT_TRUE(spun.feasible) << "shot " << i << ": " << spun.reason;
    ++tried;
    EXPECT_LT((spun.outgoing.w - s.target.spin).norm(), 0.5 * (plain.outgoing.w - s.target.spin).norm())
        << "shot " << i;
    bool on_table = false;
    const Eigen::Vector2d landing = flyCommand(model, planner.config().racket, s.ball,
                                               spun.racket, &on_table);
    ASSERT_TRUE(on_table) << "shot " << i;
    EXPECT_LT((landing - s.target.landing).norm(), 0.005) << "shot " << i;
  }
  EXPECT_GE(tried, 5);
}
