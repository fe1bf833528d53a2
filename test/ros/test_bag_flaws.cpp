// Flawed bags (issue 14 part 3): seeded random flawed BallObservation messages of every kind
// between good ones. Every good trajectory comes back with exactly its good samples, each
// dropped message is named once by its index, --strict stops at the first; the audit counts
// them in report.json (input_flaws). And a fuzz of the message checks (issue 20 "Also"): the
// converters' validation and checkObservationSample on randomly mutated messages never throw,
// and what they accept is finite and plausible.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <rosbag/bag.h>
#include <std_msgs/String.h>

#include "../fuzz_mutator.h"
#include "../tool_run.h"
#include "topspin/audit/hidden_effect.h"
#include "topspin/io/printable.h"
#include "topspin/physics/rebound_law.h"
#include "topspin/ros/bag_trajectories.h"
#include "topspin/ros/converters.h"
#include "topspin/sim/return_score.h"

using namespace topspin;
namespace fs = std::filesystem;

namespace {

enum Kind { kNan, kZeroStamp, kEmptyFrame, kWrongFrame, kRepeat, kBack, kAbsurd, kBadCov,
            kOtherType, kKinds };
const char* kKindNames[] = {"nan", "zero stamp", "empty frame", "wrong frame", "repeat",
                            "back", "absurd", "bad covariance", "other type"};

struct Written {
  std::vector<io::Trajectory> good;
  std::vector<long> flawed_index;  // 1-based message index on the topic, in bag order
};

Written writeBag(const std::string& path, const std::vector<io::Trajectory>& shots, int kind,
                 int count, unsigned seed, bool allow_other_type = true) {
  std::mt19937 rng(seed);
  Written w;
  std::vector<std::pair<size_t, size_t>> spots;
  while (static_cast<int>(spots.size()) < count) {
    const size_t j = 1 + rng() % (shots.size() - 1);
    const std::pair<size_t, size_t> s(j, rng() % (shots[j].size() - 1));
    if (std::find(spots.begin(), spots.end(), s) == spots.end()) spots.push_back(s);
  }
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  double offset = 100.0;
  long index = 0;
  for (size_t j = 0; j < shots.size(); ++j) {
    io::Trajectory g;
    for (size_t k = 0; k < shots[j].size(); ++k) {
      bridge::Observation o;
      o.t = offset + shots[j].t[k];
      o.p = shots[j].p[k];
      o.R = Eigen::Matrix3d::Identity() * 4e-6;
      const auto msg = bridge::toMsg(o, "test");
      bag.write("/topspin/observation", msg.header.stamp, msg);
      ++index;
      g.t.push_back(o.t);
      g.p.push_back(o.p);
      if (std::find(spots.begin(), spots.end(), std::make_pair(j, k)) == spots.end()) continue;
      auto bad = msg;
      const ros::Time when(o.t + 0.0001);
      bad.header.stamp = when;
      switch (kind) {
        case kNan: bad.position.z = std::nan(""); break;
        case kZeroStamp: bad.header.stamp = ros::Time(0); break;
        case kEmptyFrame: bad.header.frame_id = ""; break;
        case kWrongFrame: bad.header.frame_id = "camera_left_optical"; break;
        case kRepeat: bad.header.stamp = msg.header.stamp; break;
        case kBack: bad.header.stamp = ros::Time(o.t - 0.004); break;
        case kAbsurd: bad.position.x = 2740.0; break;
        case kBadCov: bad.position_covariance[0] = -1.0; break;
        default: break;
      }
      if (kind == kOtherType && allow_other_type) {
        std_msgs::String s;
        s.data = "not an observation";
        bag.write("/topspin/observation", when, s);
      } else {
        bag.write("/topspin/observation", when, bad);
      }
      w.flawed_index.push_back(++index);
    }
    w.good.push_back(g);
    offset += shots[j].t.back() + 0.5;
  }
  bag.close();
  return w;
}

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))).string();
}

}  // namespace

TEST(BagFlaws, EveryKindEverySeedKeepsTheGoodMessagesAndNamesEachDrop) {
  audit::ExperimentConfig cfg;
  cfg.shots = 5;
  cfg.seed = 3;
  const auto shots = audit::simulateExperiment(audit::experimentBase(), cfg);
  const std::string path = tempPath("topspin_bag_flaws") + ".bag";
  for (unsigned seed = 1; seed <= 4; ++seed) {
    for (int kind = 0; kind < kKinds; ++kind) {
      const std::string what = std::string(kKindNames[kind]) + " seed " + std::to_string(seed);
      const Written w = writeBag(path, shots, kind, 1 + (seed + kind) % 4, seed * 31 + kind);
      ASSERT_EQ(w.flawed_index.size(), static_cast<size_t>(1 + (seed + kind) % 4)) << what;
      io::InputFlaws flaws;
      std::vector<io::Trajectory> read;
      ASSERT_NO_THROW(read = bridge::readBagTrajectories(path, {}, &flaws)) << what;
      ASSERT_EQ(read.size(), w.good.size()) << what;
      for (size_t j = 0; j < read.size(); ++j) {
        ASSERT_EQ(read[j].size(), w.good[j].size()) << what;
        for (size_t k = 0; k < read[j].size(); ++k) {
          EXPECT_NEAR(read[j].t[k], w.good[j].t[k], 1e-6) << what;
          EXPECT_EQ(read[j].p[k], w.good[j].p[k]) << what;
        }
      }
      EXPECT_EQ(flaws.dropped_samples, w.flawed_index.size()) << what;
      EXPECT_EQ(flaws.skipped_trajectories, 0u) << what;
      for (long idx : w.flawed_index) {
        int hits = 0;
        for (const auto& f : flaws.items)
          hits += f.where == path + ": message " + std::to_string(idx) + " on /topspin/observation";
        EXPECT_EQ(hits, 1) << what << ": message " << idx;
      }
      bridge::BagReadOptions strict;
      strict.strict = true;
      try {
        bridge::readBagTrajectories(path, strict);
        ADD_FAILURE() << what << ": --strict accepted the bag";
      } catch (const bridge::BagError& e) {
        EXPECT_NE(std::string(e.what()).find("message " + std::to_string(w.flawed_index[0]) + " "),
                  std::string::npos)
            << what << ": " << e.what();
      }
    }
  }
  fs::remove(path);
}

TEST(BagFlaws, AuditCountsTheDroppedMessages) {
  audit::ExperimentConfig cfg;
  cfg.shots = 8;
  cfg.seed = 21;
  const auto shots = audit::simulateExperiment(audit::experimentBase(), cfg);
  const std::string path = tempPath("topspin_bag_flaws_audit") + ".bag";
  const std::string out = tempPath("topspin_bag_flaws_out");
  const Written w = writeBag(path, shots, kNan, 3, 9, false);
  const auto r = testing_tools::runTool("audit --input " + path + " --out " + out +
                                        " --folds 2 --max-findings 0 --no-plots --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream f(out + "/report.json");
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_NE(ss.str().find("\"input_flaws\": {\"dropped_samples\": 3, \"skipped_trajectories\": 0"),
            std::string::npos)
      << ss.str();
  for (long idx : w.flawed_index)
    EXPECT_NE(r.out.find("message " + std::to_string(idx) + " on /topspin/observation: trajectory"),
              std::string::npos)
        << r.out;
  const auto s = testing_tools::runTool("audit --strict --input " + path + " --out " + out + "2");
  EXPECT_EQ(s.code, 2) << s.out;
  EXPECT_NE(s.out.find("message " + std::to_string(w.flawed_index[0]) + " "), std::string::npos);
  fs::remove(path);
  fs::remove_all(out);
}

namespace {

double wild(std::mt19937& rng) {
  static const double specials[] = {0.0, -0.0, 1.0, -1.0, 1e-320, 1e300, -1e300, 2740.0, 1e6};
  switch (rng() % 5) {
    case 0: return std::nan("");
    case 1: return (rng() % 2 ? 1 : -1) * HUGE_VAL;
    case 2: return specials[rng() % 9];
    default: return std::uniform_real_distribution<double>(-3, 3)(rng);
  }
}

}  // namespace

TEST(Fuzz, MessageChecksOfTheConverters) {
  std::mt19937 rng(fuzz::seed());
  const double limit = fuzz::seconds();
  const auto t0 = std::chrono::steady_clock::now();
  long execs = 0, accepted = 0, spins_accepted = 0, brands_accepted = 0, rebounds_accepted = 0,
       commands_accepted = 0;
  bridge::BagReadOptions options;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < limit) {
    bridge::Observation o;
    o.t = 10.0;
    o.p = Eigen::Vector3d(1.0, 0.2, 0.4);
    o.R = Eigen::Matrix3d::Identity() * 4e-6;
    topspin::BallObservation m = bridge::toMsg(o, "fuzz");
    const int n = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < n; ++k) {
      switch (rng() % 7) {
        case 0: m.position.x = wild(rng); break;
        case 1: m.position.z = wild(rng); break;
        case 2: m.position_covariance[rng() % 9] = wild(rng); break;
        case 3: m.header.stamp = ros::Time(static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng() % 1000000000)); break;
        case 4: m.header.frame_id = rng() % 2 ? "" : std::string(1 + rng() % 300, static_cast<char>(rng() & 0xff)); break;
        case 5: m.pixel_u.resize(rng() % 4); break;
        default: m.camera_frames.resize(rng() % 4); break;
      }
    }
    bridge::Observation out;
    const std::string err = bridge::fromMsg(m, &out);
    if (err.empty()) {
      ASSERT_TRUE(out.p.allFinite() && std::isfinite(out.t) && out.R.allFinite());
    } else {
      ASSERT_TRUE(fuzz::oneLine(err)) << err;
    }
    bridge::Observation sample;
    const std::string why = bridge::checkObservationSample(m, options, &sample);
    if (why.empty()) {
      ++accepted;
      ASSERT_TRUE(sample.p.allFinite());
      ASSERT_LE(sample.p.cwiseAbs().maxCoeff(), 20.0);
      ASSERT_EQ(sample.frame, "table");
    } else {
      ASSERT_TRUE(fuzz::oneLine(why)) << io::printable(why);
      ASSERT_LT(why.size(), 400u);
    }
    // The other converters on mutated states and spins.
    topspin::BallState st;
    st.header.frame_id = rng() % 4 ? "table" : "";
    st.position.x = wild(rng);
    st.velocity.y = wild(rng);
    st.spin.z = wild(rng);
    st.covariance[rng() % st.covariance.size()] = wild(rng);
    for (int i = 0; i < 9; ++i) st.covariance[i * 10] = rng() % 8 ? 1e-4 : wild(rng);
    st.phase = static_cast<uint8_t>(rng() % 5);
    physics::BallState bs;
    estimation::StateCovariance cov;
    bridge::StateInfo info;
    const std::string se = bridge::fromMsg(st, &bs, &cov, &info);
    if (se.empty()) {
      ASSERT_TRUE(bs.p.allFinite() && bs.v.allFinite() && bs.w.allFinite() && cov.allFinite());
    } else {
      ASSERT_TRUE(fuzz::oneLine(se)) << se;
    }
    // A valid spin, then one to three fields mutated (a spin never valid would stop every
    // input at its covariance check: the checks behind it were never reached).
    topspin::BallSpin sp;
    sp.header.stamp = ros::Time(10.0);
    sp.header.frame_id = "table";
    sp.spin.x = 100.0;
    sp.spin_covariance = {100.0, 0, 0, 0, 100.0, 0, 0, 0, 100.0};
    sp.method = topspin::BallSpin::METHOD_BRAND;
    sp.confidence = 0.5;
    for (int k = 0, nk = 1 + static_cast<int>(rng() % 3); k < nk; ++k) {
      switch (rng() % 6) {
        case 0: sp.header.frame_id = rng() % 2 ? "" : "table"; break;
        case 1: (rng() % 2 ? sp.spin.y : sp.spin.z) = wild(rng) * (rng() % 2 ? 1.0 : 1000.0); break;
        case 2: sp.spin_covariance[rng() % 9] = wild(rng); break;
        case 3: sp.confidence = wild(rng); break;
        case 4: sp.method = static_cast<uint8_t>(rng() & 0xff); break;
        default: sp.spin.x = wild(rng); break;
      }
    }
    bridge::Spin spin;
    const std::string pe = bridge::fromMsg(sp, &spin);
    if (pe.empty()) {
      ++spins_accepted;
      ASSERT_TRUE(spin.w.allFinite() && spin.cov.allFinite() && std::isfinite(spin.t));
      ASSERT_LE(spin.w.norm(), 2000.0);
      ASSERT_TRUE(spin.confidence >= 0.0 && spin.confidence <= 1.0);
      ASSERT_LE(spin.method, topspin::BallSpin::METHOD_GIVEN);
    } else {
      ASSERT_TRUE(fuzz::oneLine(pe)) << pe;
    }
    // A brand reading, a learnt rebound model and a racket command, each valid then mutated.
    topspin::BrandObservation br;
    br.header.stamp = ros::Time(10.0);
    br.header.frame_id = "left_optical";
    br.direction.z = 1.0;
    br.direction_frame = "table";
    br.ball_radius_px = 12.0;
    br.confidence = 0.9;
    switch (rng() % 6) {
      case 0: br.direction.x = wild(rng); break;
      case 1: br.ball_radius_px = wild(rng); break;
      case 2: br.confidence = wild(rng); break;
      case 3: br.pixel_u = wild(rng); break;
      case 4: br.direction_frame = rng() % 2 ? "" : "table"; break;
      default: br.header.stamp = ros::Time(static_cast<uint32_t>(rng() % 3)); break;
    }
    bridge::BrandReading reading;
    const std::string be = bridge::fromMsg(br, &reading);
    if (be.empty()) {
      ++brands_accepted;
      ASSERT_TRUE(reading.direction.allFinite() && std::isfinite(reading.ball_radius_px) &&
                  std::isfinite(reading.pixel_u) && std::isfinite(reading.t));
      ASSERT_NEAR(reading.direction.norm(), 1.0, 1e-9);
      ASSERT_GT(reading.ball_radius_px, 0.0);
    } else {
      ASSERT_TRUE(fuzz::oneLine(be)) << be;
    }
    topspin::ReboundParameters rp;
    rp.model = "sliding_rolling";
    rp.restitution = 0.9;
    rp.friction = 0.2;
    switch (rng() % 4) {
      case 0: rp.restitution = wild(rng); break;
      case 1: rp.friction = wild(rng); break;
      case 2: rp.linear_coefficients[rng() % 10] = wild(rng); break;
      default: rp.model = rng() % 2 ? "zhang_linear" : std::string(1 + rng() % 40, static_cast<char>(rng() & 0xff)); break;
    }
    rebound::ReboundParams law;
    const std::string re = bridge::fromMsg(rp, &law);
    if (re.empty()) {
      ++rebounds_accepted;
      ASSERT_TRUE(std::isfinite(law.restitution) && std::isfinite(law.friction) &&
                  law.b1.allFinite() && law.b2.allFinite() && std::isfinite(law.b3) &&
                  law.b4.allFinite() && law.b5.allFinite() && std::isfinite(law.b6));
      ASSERT_EQ(rebound::validate(law), "");
    } else {
      ASSERT_TRUE(fuzz::oneLine(re)) << io::printable(re);
    }
    topspin::RacketCommand rc;
    rc.header.stamp = ros::Time(10.0);
    rc.hit_time = ros::Time(10.4);
    rc.feasible = true;
    rc.racket_normal.x = -1.0;
    rc.racket_velocity.x = 2.0;
    rc.landing.x = 0.9;
    rc.landing_covariance = {1e-4, 0, 0, 1e-4};
    rc.plan_time = 2e-4;
    switch (rng() % 6) {
      case 0: rc.racket_normal.y = wild(rng); break;
      case 1: rc.racket_velocity.z = wild(rng); break;
      case 2: (rng() % 2 ? rc.landing.x : rc.target.y) = wild(rng); break;
      case 3: rc.landing_covariance[rng() % 4] = wild(rng); break;
      case 4: rc.plan_time = wild(rng); break;
      default: rc.feasible = rng() % 2; break;
    }
    sim::ReturnCommandRecord command;
    const std::string ce = bridge::fromMsg(rc, &command);
    if (ce.empty() && command.feasible) {
      ++commands_accepted;
      ASSERT_TRUE(command.racket.normal.allFinite() && command.racket.velocity.allFinite() &&
                  command.expected.allFinite() && command.covariance.allFinite() &&
                  command.target.allFinite() && std::isfinite(command.plan_time))
          << "a feasible command with a non-finite field was accepted";
      ASSERT_NEAR(command.racket.normal.norm(), 1.0, 1e-3);
    } else if (!ce.empty()) {
      ASSERT_TRUE(fuzz::oneLine(ce)) << ce;
    }
    ++execs;
  }
  std::printf("[fuzz] message_checks: %ld executions (%ld observations, %ld spins, %ld brand "
              "readings, %ld rebound models, %ld racket commands accepted) in %.1f s (seed %u)\n",
              execs, accepted, spins_accepted, brands_accepted, rebounds_accepted,
              commands_accepted, limit, fuzz::seed());
  RecordProperty("message_checks_executions", std::to_string(execs));
  EXPECT_GT(execs, 10);
  // Every check is reached past its first refusal: some of each kind pass.
  EXPECT_GT(accepted, 0);
  EXPECT_GT(spins_accepted, 0);
  EXPECT_GT(brands_accepted, 0);
  EXPECT_GT(rebounds_accepted, 0);
  EXPECT_GT(commands_accepted, 0);
}
