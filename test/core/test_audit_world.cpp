// The audit in worlds it was not built for (issue 15): seeded random base law (friction
// sliding/rolling, constant per-axis restitution, 001 eq 20, speed-dependent restitution),
// drag level 0.9-1.1, table height ±3 cm, spin range none/150/300/500 rad/s, spin columns or
// not, and a hidden effect drawn at random. The audit always gets experimentBase().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>

#include <Eigen/Geometry>
#include <random>

#include "topspin/audit/audit.h"
#include "topspin/audit/fit.h"
#include "topspin/audit/hidden_effect.h"
#include "topspin/audit/stats.h"

namespace topspin {
namespace {

constexpr int kShots = 18;

audit::AuditReport auditWorld(const audit::World& w) {
  audit::AuditOptions opt;
  opt.spin_noise = w.spin_columns ? w.spin_noise : opt.spin_noise;
  const audit::AuditReport rep =
      audit::runAudit(audit::simulateWorld(w, kShots), audit::experimentBase(), opt);
  std::string all;
  for (const auto& f : rep.findings) all += " " + f.effect;
  std::cout << w.describe() << " ->" << all << " (" << rep.verdict << ", " << rep.seconds
            << " s; " << rep.spin_evidence << ")\n";
  return rep;
}

bool anySpinEffect(const audit::AuditReport& rep) {
  for (const auto& f : rep.findings)
    if (audit::isSpinEffect(f.effect)) return true;
  return false;
}

TEST(RandomWorld, IsSeededAndKeepsItsRules) {
  for (std::uint64_t s = 0; s < 400; ++s) {
    const audit::World w = audit::randomWorld(s);
    const audit::World again = audit::randomWorld(s);
    ASSERT_EQ(w.describe(), again.describe());
    EXPECT_GE(w.drag_scale, 0.9);
    EXPECT_LE(w.drag_scale, 1.1);
    EXPECT_LE(std::abs(w.table_dz), 0.03);
    EXPECT_TRUE(w.spin_max == 0 || w.spin_max == 150 || w.spin_max == 300 || w.spin_max == 500);
    const bool spin_effect = audit::isSpinEffect(w.hidden) || w.hidden == "spin_measurement_frame";
    if (spin_effect) {
      EXPECT_GE(w.spin_max, 300.0) << w.describe();
    }
    if (w.hidden == "magnus" || w.hidden == "spin_measurement_frame") {
      EXPECT_TRUE(w.spin_columns);
    }
    if (w.hidden == "bounce_spin_friction" || w.hidden == "restitution_speed_dependence") {
      EXPECT_EQ(w.law, "sliding_rolling");
    }
    if (w.hidden == "table_offset") {
      // The hidden offset adds to the world's own table height: never cancels it.
      EXPECT_GE(std::abs(w.table_dz + w.hidden_size), 0.005) << w.describe();
      EXPECT_GE(w.table_dz * w.hidden_size, 0.0) << w.describe();
      EXPECT_NEAR(w.truth.table.surface_z - audit::experimentBase().table.surface_z,
                  w.table_dz + w.hidden_size, 1e-12) << w.describe();
    }
    EXPECT_EQ(physics::validate(w.truth), "") << w.describe();
  }
  // Every law, spin range and hidden effect is drawn.
  std::map<std::string, int> seen;
  for (std::uint64_t s = 0; s < 400; ++s) {
    const audit::World w = audit::randomWorld(s);
    ++seen[w.law];
    ++seen[w.hidden.empty() ? "none" : w.hidden];
    ++seen["spin" + std::to_string(static_cast<int>(w.spin_max))];
  }
  for (const auto& n : audit::worldEffects()) EXPECT_GT(seen[n], 0) << n;
  for (const char* n : {"sliding_rolling", "per_axis_restitution", "linear_001",
                        "speed_dependent_restitution", "none", "spin0", "spin150", "spin300",
                        "spin500"})
    EXPECT_GT(seen[n], 0) << n;
}

// Each law of the audit's family, at the world's coefficients, bounces like the world's law
// (so the family the audit selects from holds every base the worlds draw).
TEST(AuditLaws, TheFamilyReproducesEveryWorldsBounce) {
  std::mt19937_64 rng(606);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const std::map<std::string, std::string> law_of = {
      {"sliding_rolling", "sliding_rolling"},
      {"speed_dependent_restitution", "sliding_rolling"},
      {"per_axis_restitution", "per_axis_restitution"},
      {"linear_001", "linear_001"}};
  for (const auto& kv : law_of) {
    audit::WorldOptions wo;
    wo.law = kv.first;
    wo.hidden = "none";
    const audit::World w = audit::randomWorld(rng() % 1000, wo);
    audit::ModelSpec spec;
    spec.base = audit::experimentBase();
    spec.law = kv.second;
    const rebound::ReboundParams& t = w.truth.rebound;
    std::vector<double> th;
    if (kv.second == "sliding_rolling") th = {t.restitution, t.friction, t.restitution_slope};
    if (kv.second == "per_axis_restitution") th = {t.kx, -t.kz};
    if (kv.second == "linear_001") th = {t.b1.x(), -t.b3};
    ASSERT_EQ(static_cast<int>(th.size()), spec.lawDim());
    const physics::Model m = spec.model(th.data());
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d v(6 * U(rng), 2 * U(rng), -1.0 - 4.0 * std::abs(U(rng)));
      const Eigen::Vector3d om(400 * U(rng), 400 * U(rng), 400 * U(rng));
      const auto a = rebound::applyRebound(m.rebound, v, om);
      const auto b = rebound::applyRebound(t, v, om);
      EXPECT_LT((a.v - b.v).norm() + 1e-3 * (a.w - b.w).norm(), 1e-12) << kv.first;
    }
  }
}

// A hidden effect drawn at random in a random world is named first (seeded draws).
TEST(AuditWorld, RandomHiddenEffectIsNamedFirst) {
  std::mt19937_64 rng(15015);
  for (int k = 0; k < 2; ++k) {
    audit::WorldOptions wo;
    wo.none_fraction = 0.0;
    const audit::World w = audit::randomWorld(rng() % 100000, wo);
    const audit::AuditReport rep = auditWorld(w);
    EXPECT_EQ(audit::firstNamed(w, rep.findings), w.hidden) << w.describe();
    if (w.spin_max == 0) {
      EXPECT_FALSE(anySpinEffect(rep)) << w.describe();
    }
  }
}

// Null data from a random base: only base-level findings (rebound_law, drag, table_offset),
// never a spin effect.
TEST(AuditWorld, NullDataFromARandomBaseGivesOnlyBaseFindings) {
  std::mt19937_64 rng(4711);
  for (int k = 0; k < 2; ++k) {
    audit::WorldOptions wo;
    wo.hidden = "none";
    const audit::World w = audit::randomWorld(rng() % 100000, wo);
    const audit::AuditReport rep = auditWorld(w);
    EXPECT_EQ(audit::firstNamed(w, rep.findings), "none") << w.describe();
    EXPECT_FALSE(anySpinEffect(rep)) << w.describe();
    EXPECT_NE(rep.verdict, "unexplained") << w.describe() << ": " << rep.verdict_reason;
  }
}

// Spin-free shots of another base with no spin columns: the latent spin is not supported
// and no spin effect is named, whatever the hidden flight effect.
TEST(AuditWorld, SpinFreeDataNeverGetsASpinEffect) {
  std::mt19937_64 rng(2718);
  audit::WorldOptions wo;
  wo.spin_range = 0;
  wo.spin_columns = 0;
  const char* flight[] = {"wind", "gravity_bias", "none"};
  wo.hidden = flight[rng() % 3];
  wo.law = rng() % 2 ? "per_axis_restitution" : "linear_001";
  const audit::World w = audit::randomWorld(rng() % 100000, wo);
  const audit::AuditReport rep = auditWorld(w);
  EXPECT_FALSE(rep.spin_supported) << rep.spin_evidence;
  EXPECT_FALSE(anySpinEffect(rep));
  EXPECT_EQ(audit::firstNamed(w, rep.findings), w.hidden.empty() ? "none" : w.hidden);
}

// The spin sensor mounted differently (a random rotation or a sign convention): named, and
// the rotation recovered.
TEST(AuditWorld, SpinMeasurementFrameIsNamedAndRecovered) {
  std::mt19937_64 rng(31415);
  audit::WorldOptions wo;
  wo.hidden = "spin_measurement_frame";
  const audit::World w = audit::randomWorld(rng() % 100000, wo);
  const audit::AuditReport rep = auditWorld(w);
  ASSERT_FALSE(rep.findings.empty());
  EXPECT_EQ(audit::firstNamed(w, rep.findings), "spin_measurement_frame");
  const audit::Finding& f = rep.findings[0];
  ASSERT_EQ(f.effect, "spin_measurement_frame");
  // The fitted N (flight = N measured) must undo the world's frame: N * frame ~ identity.
  const double sign = f.parameters.at("spin_measurement_frame.sign");
  const double scale = f.parameters.at("spin_measurement_frame.scale");
  const Eigen::Vector3d axis(f.parameters.at("spin_measurement_frame.axis_x"),
                             f.parameters.at("spin_measurement_frame.axis_y"),
                             f.parameters.at("spin_measurement_frame.axis_z"));
  const double angle = f.parameters.at("spin_measurement_frame.angle_deg") * M_PI / 180.0;
  const Eigen::Matrix3d n = sign * scale * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  EXPECT_LT((n * w.spin_frame - Eigen::Matrix3d::Identity()).norm(), 0.35)
      << "N*frame =\n" << n * w.spin_frame;
  EXPECT_LT(f.rmse_after_m, f.rmse_before_m);
}

// A sign convention (a spin sensor whose frame has the other handedness) at spins up to
// 300 rad/s in only 12 trajectories: named first, with the sign. Seeded world draw, the first
// one whose hidden frame has determinant -1.
TEST(AuditWorld, ASignConventionAtModerateSpinIsNamedWithItsSign) {
  std::mt19937_64 rng(2718);
  audit::WorldOptions wo;
  wo.hidden = "spin_measurement_frame";
  wo.spin_range = 2;    // 300 rad/s
  wo.spin_columns = 1;
  audit::World w;
  bool found = false;
  for (int k = 0; k < 200 && !found; ++k) {
    w = audit::randomWorld(rng() % 100000, wo);
    found = w.spin_frame.determinant() < 0;
  }
  ASSERT_TRUE(found);
  audit::AuditOptions opt;
  opt.spin_noise = w.spin_noise;
  const audit::AuditReport rep =
      audit::runAudit(audit::simulateWorld(w, 12), audit::experimentBase(), opt);
  std::cout << w.describe() << " -> " << (rep.findings.empty() ? "-" : rep.findings[0].effect)
            << " (" << rep.verdict << ")\n";
  ASSERT_FALSE(rep.findings.empty());
  EXPECT_EQ(audit::firstNamed(w, rep.findings), "spin_measurement_frame");
  const audit::Finding& f = rep.findings[0];
  ASSERT_EQ(f.effect, "spin_measurement_frame");
  EXPECT_EQ(f.parameters.at("spin_measurement_frame.sign"), -1.0);
  EXPECT_LT(f.rmse_after_m, 0.6 * f.rmse_before_m);
}

// The spin frame fitted on the positions alone (no pre-bounce spin pairs): a world's frame
// (random rotation or sign convention, random base law) through the whole flight of 8 shots,
// the frame starting 25 deg and 15 % off the truth: the fit undoes the sensor's frame.
TEST(AuditFit, TheSpinFrameIsRecoveredFromThePositions) {
  std::mt19937_64 rng(9119);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  audit::WorldOptions wo;
  wo.hidden = "spin_measurement_frame";
  wo.spin_range = 3;  // 500 rad/s
  const char* laws[] = {"sliding_rolling", "speed_dependent_restitution", "per_axis_restitution",
                        "linear_001"};
  wo.law = laws[rng() % 4];
  const audit::World w = audit::randomWorld(rng() % 100000, wo);
  std::cout << w.describe() << "\n";
  audit::ModelSpec spec;
  spec.base = w.truth;  // the world's own laws: only the frame is unknown
  spec.base.table.net = false;
  spec.spin_known = true;
  spec.effects = {"spin_measurement_frame"};
  // Start: the truth's inverse frame turned by 25 deg about a random axis, scaled by 0.85.
  const Eigen::Matrix3d n_true = w.spin_frame.inverse();
  const double sign = n_true.determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Vector3d axis = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
  const Eigen::AngleAxisd start(Eigen::AngleAxisd(25.0 * M_PI / 180.0, axis).toRotationMatrix() *
                                (sign * n_true));
  std::vector<double> th = spec.initialShared();
  const int o = spec.offsetOf("spin_measurement_frame");
  for (int k = 0; k < 3; ++k) th[static_cast<size_t>(o + k)] = start.angle() * start.axis()[k];
  th[static_cast<size_t>(o + 3)] = 0.85 * sign;
  std::vector<audit::FitData> data;
  std::vector<audit::Latent> lat;
  std::vector<int> all;
  for (const auto& tr : audit::simulateWorld(w, 8)) {
    audit::FitData d;
    d.t = tr.t;
    d.p = tr.p;
    d.spin = tr.spin;
    d.bounce_index = audit::detectBounce(d.t, d.p, 0.002);
    audit::Latent x;
    audit::fitLatentProgressive(spec, th, d, &x);
    all.push_back(static_cast<int>(data.size()));
    data.push_back(d);
    lat.push_back(x);
  }
  audit::fitJoint(spec, data, all, &lat, &th, 0.002);
  const Eigen::Matrix3d n = spec.spinMap(th.data());
  EXPECT_LT((n * w.spin_frame - Eigen::Matrix3d::Identity()).norm(), 0.12)
      << "N*frame =\n" << n * w.spin_frame;
  // The flights fitted to the noise level (median trajectory).
  std::vector<double> rms;
  for (size_t i = 0; i < data.size(); ++i)
    rms.push_back(std::sqrt(audit::trajectorySsr(spec, spec.model(th.data()), lat[i], data[i],
                                                 th.data()) /
                            static_cast<double>(data[i].size())));
  std::sort(rms.begin(), rms.end());
  EXPECT_LT(rms[rms.size() / 2], 1.3 * std::sqrt(3.0) * 0.002);
}

// A decaying spin looks like a frame with scale < 1, a C_M mismatch like a scale: with the
// measured spin in the right frame, neither is taken for spin_measurement_frame (random
// hidden effect of the two, random size and base law, spin columns).
TEST(AuditWorld, ADecayingOrRescaledSpinIsNotTakenForASpinFrame) {
  std::mt19937_64 rng(6060);
  audit::WorldOptions wo;
  wo.hidden = rng() % 2 ? "spin_decay" : "magnus";
  wo.spin_columns = 1;
  wo.spin_range = 2 + static_cast<int>(rng() % 2);
  const audit::World w = audit::randomWorld(rng() % 100000, wo);
  const audit::AuditReport rep = auditWorld(w);
  EXPECT_TRUE(rep.spin_supported) << rep.spin_evidence;
  for (const auto& f : rep.findings) EXPECT_NE(f.effect, "spin_measurement_frame") << f.evidence;
  EXPECT_NE(audit::firstNamed(w, rep.findings), "spin_measurement_frame");
}

}  // namespace
}  // namespace topspin

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
