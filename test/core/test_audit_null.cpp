// The audit on data it must not explain with a confident cause: null data (the current model
// is the truth) gives `none`; a time-varying gust outside the vocabulary is `unexplained`.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "topspin/audit/audit.h"
#include "topspin/audit/hidden_effect.h"
#include "topspin/physics/flight_law.h"
#include "topspin/physics/model.h"
#include "topspin/physics/rebound_law.h"

namespace topspin {
namespace {

TEST(AuditNull, NoEffectGivesNone) {
  audit::ExperimentConfig cfg;
  cfg.shots = 20;
  cfg.seed = 31337;
  const auto data = audit::simulateExperiment(audit::experimentBase(), cfg);
  const audit::AuditReport rep = audit::runAudit(data, audit::experimentBase());
  EXPECT_EQ(rep.verdict, "none") << rep.verdict_reason;
  EXPECT_TRUE(rep.findings.empty());
  // The held-out RMSE sits at the noise level: sqrt(3) x 2 mm.
  EXPECT_NEAR(rep.base_rmse_m, std::sqrt(3.0) * 0.002, 0.0006);
  EXPECT_NEAR(rep.noise_sigma_m, 0.002, 0.0003);
}

/// Shots flown with a lateral gust a_y(t) = A sin(2π t / T + φ) of random phase per shot (no
/// shared parameter of the vocabulary can produce it), RK4 at 1 ms with the bounce located
/// by a sub-step, measured at 150 Hz with 2 mm noise.
std::vector<io::Trajectory> gustData(std::uint64_t seed, double amplitude, double period,
                                     const physics::Model& model = audit::experimentBase()) {
  sim::ShotConfig sc;
  sc.shots = 20;
  sc.seed = seed;
  sc.speed_min = 4.0;
  sc.speed_max = 14.0;
  sc.spin_max = 500.0;
  const auto starts = sim::generateShots(sc, model);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> U(0.0, 6.283185307179586);
  std::normal_distribution<double> N(0.0, 0.002);
  const double r = model.flight.ball.radius;
  std::vector<io::Trajectory> out;
  for (size_t i = 0; i < starts.size(); ++i) {
    const double phase = U(rng);
    // The flight law's RK4 step with the gust as an external acceleration at each stage.
    const physics::FlightCoefficients<double> law = physics::flightCoefficients(model.flight);
    auto step = [&](const physics::BallState& s, double h) {
      auto gust = [&](double tau) {
        return Eigen::Vector3d(
            0, amplitude * std::sin(6.283185307179586 * (s.t + tau) / period + phase), 0);
      };
      physics::BallState o = s;
      o.t = s.t + h;
      physics::rk4Step<double, double>(law, &o.p, &o.v, &o.w, h, gust);
      return o;
    };
    io::Trajectory tr;
    tr.id = "gust-" + std::to_string(i);
    tr.has_spin = true;
    tr.spin = starts[i].w;
    physics::BallState s = starts[i];
    const double h = 0.001, frame = 1.0 / 150.0;
    double next_frame = 0.0;
    while (s.t < 1.5 && s.p.x() > -1.6 && s.p.z() > -0.5) {
      if (s.t >= next_frame - 1e-12) {
        tr.t.push_back(s.t);
        tr.p.push_back(s.p + Eigen::Vector3d(N(rng), N(rng), N(rng)));
        next_frame += frame;
      }
      const double dt = std::min(h, next_frame - s.t);
      physics::BallState n = step(s, dt);
      const double zc = model.table.surface_z + r;
      if (n.p.z() < zc && n.v.z() < 0 && model.table.onSurface(n.p.x(), n.p.y())) {
        const double a = (s.p.z() - zc) / (s.p.z() - n.p.z());
        n = step(s, a * dt);
        const auto rb = rebound::applyRebound(model.rebound, n.v, n.w);
        n.v = rb.v;
        n.w = rb.w;
        n.p.z() = zc;
      }
      s = n;
    }
    out.push_back(tr);
  }
  return out;
}

TEST(AuditOutOfVocabulary, TimeVaryingGustIsNotAConfidentCause) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double amplitude = 1.5 + 1.5 * U(rng);  // [m/s^2], a gusty hall
  const double period = 0.25 + 0.25 * U(rng);   // [s]
  const audit::AuditReport rep =
      audit::runAudit(gustData(2024, amplitude, period), audit::experimentBase());
  EXPECT_GT(rep.base_rmse_m, 2.0 * std::sqrt(3.0) * 0.002) << "the gust must be visible";
  EXPECT_EQ(rep.verdict, "unexplained") << rep.verdict_reason;
  for (const auto& f : rep.findings) std::cout << "gust finding (not confident): " << f.effect << "\n";
  std::cout << "gust " << amplitude << " m/s^2, " << period << " s: RMSE " << rep.base_rmse_m
            << " -> " << rep.final_rmse_m << "\n";
}

// The gust in a random world (its own base law, drag level and table height): still
// `unexplained`, never a confident cause.
TEST(AuditOutOfVocabulary, GustInARandomWorldIsUnexplained) {
  std::mt19937_64 rng(1515);
  audit::WorldOptions wo;
  wo.hidden = "none";
  const audit::World w = audit::randomWorld(rng() % 100000, wo);
  const double amplitude = 1.5 + 1.5 * std::uniform_real_distribution<double>(0, 1)(rng);
  const audit::AuditReport rep =
      audit::runAudit(gustData(77, amplitude, 0.3, w.truth), audit::experimentBase());
  std::cout << w.describe() << ", gust " << amplitude << ": " << rep.verdict << "\n";
  EXPECT_EQ(rep.verdict, "unexplained") << w.describe() << ": " << rep.verdict_reason;
}

// Control: the same hand-written integrator without the gust is explained by the current
// model (so the verdict above comes from the gust, not from the integrator).
TEST(AuditOutOfVocabulary, ControlWithoutGustGivesNone) {
  const audit::AuditReport rep = audit::runAudit(gustData(2024, 0.0, 0.3), audit::experimentBase());
  EXPECT_EQ(rep.verdict, "none") << rep.verdict_reason;
}

}  // namespace
}  // namespace topspin

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
