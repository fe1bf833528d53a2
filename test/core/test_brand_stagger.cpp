// Staggered camera triggers for the brand spin (issue 7): with head 1 triggered half a frame
// after head 0 the brand is read at two interleaved phases, so a rate that aliases at uniform
// 120 fps sampling (r and r - 2π/T fit alike) is resolved from the brand alone, without a
// trajectory prior; the same track with both heads triggered together is refused, never
// reported wrong. Also the scene's per-head trigger times and its refusal of a bad offset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "topspin/physics/propagator.h"
#include "topspin/sim/brand_scene.h"
#include "topspin/vision/brand_spin.h"

#include "brand_directions.h"

using namespace topspin;
using namespace topspin::vision;
using topspin::test::jitter;
using topspin::test::randomUnit;

namespace {

/// Two cameras read the brand of a ball spinning at w for `frames` frames at 120 fps; camera 1
/// exposes `offset` frame periods after camera 0. Readings at one instant are fused.
BrandSpinEstimate track(const Eigen::Vector3d& w, const Eigen::Vector3d& d0, double offset,
                        int frames, std::mt19937_64& rng) {
  const double T = 1 / 120.0;
  BrandSpinEstimator est;
  std::uniform_real_distribution<double> conf(0.6, 1.0);
  auto dirAt = [&](double t) { return Eigen::AngleAxisd(w.norm() * t, w.normalized()) * d0; };
  for (int i = 0; i < frames; ++i) {
    const double t0 = i * T, t1 = t0 + offset * T;
    const BrandSample a{jitter(dirAt(t0), 1.5, rng), conf(rng)};
    const BrandSample b{jitter(dirAt(t1), 1.5, rng), conf(rng)};
    if (offset == 0.0) {
      EXPECT_TRUE(est.addFrame(t0, {a, b}));
    } else {
      EXPECT_TRUE(est.addFrame(t0, {a}));
      EXPECT_TRUE(est.addFrame(t1, {b}));
    }
  }
  return est.estimate();  // no prior
}

/// One camera reads the brand for `frames` frames, frame i exposed at (i + delay[i mod n]) T
/// (uniform when `delay` is empty).
BrandSpinEstimate trackOne(const Eigen::Vector3d& w, const Eigen::Vector3d& d0,
                           const std::vector<double>& delay, int frames, std::mt19937_64& rng) {
  const double T = 1 / 120.0;
  BrandSpinEstimator est;
  std::uniform_real_distribution<double> conf(0.6, 1.0);
  for (int i = 0; i < frames; ++i) {
    const double t = (i + (delay.empty() ? 0.0 : delay[i % delay.size()])) * T;
    const Eigen::Vector3d d = Eigen::AngleAxisd(w.norm() * t, w.normalized()) * d0;
    EXPECT_TRUE(est.addFrame(t, {BrandSample{jitter(d, 1.5, rng), conf(rng)}}));
  }
  return est.estimate();  // no prior
}

}  // namespace

TEST(BrandStagger, JitteredFramesResolveTheAliasWithOneCamera) {
  // One camera alone (the other head sees the far side of the ball): at uniform 120 fps the
  // rates r and r - 2π/T fit alike and are refused; with the frames alternately 1.1 T and
  // 0.9 T apart (sim::BrandSceneConfig::trigger_jitter {0, 0.1}) no alias fits both spacings.
  std::mt19937_64 rng(4051);
  std::uniform_real_distribution<double> U(0, 1);
  int resolved = 0, refused_uniform = 0;
  const int tracks = 30;
  for (int i = 0; i < tracks; ++i) {
    const double rate = 80 + 520 * U(rng);  // 80-600 rad/s: every one has an alias in range
    const Eigen::Vector3d w = randomUnit(rng) * rate;
    const Eigen::Vector3d ax = w.normalized();
    const double lat = (40 + 100 * U(rng)) * M_PI / 180;
    Eigen::Vector3d d0 = Eigen::AngleAxisd(lat, ax.unitOrthogonal()) * ax;
    d0 = Eigen::AngleAxisd(2 * M_PI * U(rng), ax) * d0;
    const int frames = 6 + static_cast<int>(5 * U(rng));  // 6-10 frames
    std::mt19937_64 rng_a = rng, rng_b = rng;  // the same reading noise for both timings
    rng.discard(1000);
    const BrandSpinEstimate jit = trackOne(w, d0, {0.0, 0.1}, frames, rng_a);
    const BrandSpinEstimate unif = trackOne(w, d0, {}, frames, rng_b);
    EXPECT_FALSE(unif.valid) << "rate " << rate << " reported " << unif.rate;
    if (!unif.valid) ++refused_uniform;
    if (jit.valid) {
      ++resolved;
      EXPECT_LT(sim::rateErrorPct(jit.w, w), 3.0) << "rate " << rate;
      EXPECT_LT(sim::axisErrorDeg(jit.w, w), 5.0) << "rate " << rate;
    }
  }
  std::printf("one camera: uniform frames refused %d of %d, jittered frames resolved %d of %d\n",
              refused_uniform, tracks, resolved, tracks);
  EXPECT_EQ(refused_uniform, tracks);
  EXPECT_GE(resolved, tracks * 9 / 10);
}

TEST(BrandStagger, InterleavedPhasesResolveTheAliasWithoutAPrior) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> U(0, 1);
  const double alias = 2 * M_PI * 120.0;  // 754 rad/s
  int resolved = 0, refused_uniform = 0;
  const int tracks = 30;
  for (int i = 0; i < tracks; ++i) {
    // A rate whose alias r - 2π/T lies inside the 700 rad/s search range, about a random axis,
    // the brand 40-140 deg from the axis.
    const double rate = 420 + 180 * U(rng);
    ASSERT_LT(std::abs(rate - alias), 700.0);
    const Eigen::Vector3d w = randomUnit(rng) * rate;
    const Eigen::Vector3d ax = w.normalized();
    const double lat = (40 + 100 * U(rng)) * M_PI / 180;
    Eigen::Vector3d d0 = Eigen::AngleAxisd(lat, ax.unitOrthogonal()) * ax;
    d0 = Eigen::AngleAxisd(2 * M_PI * U(rng), ax) * d0;
    const int frames = 6 + static_cast<int>(5 * U(rng));  // 6-10 frames per camera

    std::mt19937_64 rng_a = rng, rng_b = rng;  // the same reading noise for both timings
    rng.discard(1000);
    const BrandSpinEstimate stag = track(w, d0, 0.5, frames, rng_a);
    const BrandSpinEstimate unif = track(w, d0, 0.0, frames, rng_b);
    // At uniform sampling the alias fits as well: refused (never a confident wrong rate).
    EXPECT_FALSE(unif.valid) << "rate " << rate << " reported " << unif.rate;
    if (!unif.valid) {
      ++refused_uniform;
      EXPECT_NE(unif.reason.find("ambiguous"), std::string::npos) << unif.reason;
    }
    // Interleaved: the alias is excluded by the half-frame readings; the spin is right.
    if (stag.valid) {
      ++resolved;
      EXPECT_LT(sim::rateErrorPct(stag.w, w), 3.0);
      EXPECT_LT(sim::axisErrorDeg(stag.w, w), 5.0);
      EXPECT_EQ(stag.frames, 2 * frames);  // every reading its own point of the track
    }
  }
  std::printf("aliasing rates: offset 0 refused %d of %d, interleaved resolved %d of %d\n",
              refused_uniform, tracks, resolved, tracks);
  EXPECT_EQ(refused_uniform, tracks);
  EXPECT_GE(resolved, tracks * 9 / 10);
}

TEST(BrandStagger, SceneTriggersHeadOneHalfAFrameLater) {
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  sim::BrandSceneConfig cfg;  // default: head 1 at half a frame, odd frames 0.1 frame later
  ASSERT_EQ(cfg.trigger_offset.size(), 2u);
  ASSERT_EQ(cfg.trigger_jitter, (std::vector<double>{0.0, 0.1}));
  EXPECT_DOUBLE_EQ(cfg.triggerDelay(1), 0.5 / cfg.rate_hz);
  EXPECT_DOUBLE_EQ(cfg.triggerDelay(0, 3), -0.1 / cfg.rate_hz);
  EXPECT_DOUBLE_EQ(cfg.triggerDelay(1, 3), 0.4 / cfg.rate_hz);
  physics::BallState s0;
  s0.p = Eigen::Vector3d(1.2, 0.1, 0.3);
  s0.v = Eigen::Vector3d(-7, 0.2, 1.0);
  s0.w = Eigen::Vector3d(120, -380, 90);
  std::vector<double> ts;
  for (int k = 0; k < 12; ++k) ts.push_back(k / cfg.rate_hz);
  std::mt19937_64 rng(11);
  int at0 = 0, at_half = 0, readings = 0;
  std::vector<sim::BrandFrame> frames;
  // A few initial orientations: each head reads the brand on some of them.
  for (int o = 0; o < 4; ++o) {
    const Eigen::Quaterniond q0(Eigen::AngleAxisd(1.1 + 1.7 * o, randomUnit(rng)));
    frames = sim::filmBrandSpin(cfg, prop.statesAt(s0, ts), q0, std::nullopt, rng);
    for (size_t i = 0; i < frames.size(); ++i) {
      const sim::BrandFrame& f = frames[i];
      ASSERT_EQ(f.sample_t.size(), f.samples.size());
      for (size_t j = 0; j < f.samples.size(); ++j) {
        ++readings;
        const double dt = (f.sample_t[j] - f.t) * cfg.rate_hz;
        const double jit = cfg.trigger_jitter[i % 2];
        if (std::abs(dt + jit) < 1e-9) ++at0;
        else if (std::abs(dt - 0.5 + jit) < 1e-9) ++at_half;
        else ADD_FAILURE() << "reading at " << dt << " frames after frame " << i;
        // Each reading is compared with the truth at its own time.
        EXPECT_LT(std::acos(std::clamp(f.samples[j].dir.dot(f.sample_truth[j]), -1.0, 1.0)),
                  15 * M_PI / 180);
      }
    }
  }
  EXPECT_GT(at0, 0);
  EXPECT_GT(at_half, 0);
  // Re-estimation from the stored samples reproduces the filmed track.
  const BrandSpinEstimate again =
      sim::reestimate(cfg.spin, frames, frames.size() - 1, std::nullopt, std::nullopt);
  EXPECT_EQ(again.frames, frames.back().estimate.frames);
  EXPECT_EQ(again.valid, frames.back().estimate.valid);
  EXPECT_LE(again.frames, readings);
  std::printf("scene readings: %d at the head-0 trigger, %d half a frame later\n", at0, at_half);
}

TEST(BrandStagger, BadTriggerOffsetIsRefused) {
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  physics::BallState s0;
  s0.p = Eigen::Vector3d(1.2, 0.0, 0.3);
  s0.v = Eigen::Vector3d(-7, 0.0, 1.0);
  const auto truth = prop.statesAt(s0, {0.0, 1 / 120.0});
  std::mt19937_64 rng(3);
  for (const std::vector<double>& bad :
       {std::vector<double>{0.0, 1.0}, std::vector<double>{-0.1, 0.5},
        std::vector<double>{0.0, std::nan("")}, std::vector<double>{0.0, 0.5, 0.25}}) {
    sim::BrandSceneConfig cfg;
    cfg.trigger_offset = bad;
    EXPECT_FALSE(cfg.validate().empty());
    EXPECT_THROW(sim::filmBrandSpin(cfg, truth, Eigen::Quaterniond::Identity(), std::nullopt, rng),
                 std::invalid_argument);
  }
}
