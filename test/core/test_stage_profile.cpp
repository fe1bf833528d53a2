// eval::StageProfile: per-stage latency intervals of the image pipeline from the wall times the
// nodelets publish (FrameTiming), and which stage the slowest frames spent their time in.
#include <gtest/gtest.h>

#include <random>

#include "topspin/eval/stage_profile.h"

namespace topspin {
namespace {

TEST(StageProfile, RefusesBadStageListsAndUnknownStages) {
  EXPECT_THROW(eval::StageProfile({"only"}), std::invalid_argument);
  EXPECT_THROW(eval::StageProfile({"a", "b", "a"}), std::invalid_argument);
  eval::StageProfile p({"a", "b"});
  EXPECT_FALSE(p.add(1, "c", 1.0));
  EXPECT_FALSE(p.add(1, "a", std::nan("")));
  EXPECT_TRUE(p.add(1, "a", 1.0));
  const eval::StageSummary s = p.summary();
  EXPECT_EQ(s.frames, 0);
  EXPECT_EQ(s.incomplete, 1);
}

TEST(StageProfile, FindsTheStageThatMakesTheTailWhateverItIs) {
  const std::vector<std::string> stages = eval::StageProfile::imagePipelineStages();
  std::mt19937_64 rng(4242);
  for (int trial = 0; trial < 4; ++trial) {
    // The slow stage and its extra delay are drawn at random; 2 % of the frames carry it.
    const std::size_t slow = std::uniform_int_distribution<std::size_t>(0, stages.size() - 2)(rng);
    const double extra = std::uniform_real_distribution<double>(0.002, 0.01)(rng);
    std::normal_distribution<double> jitter(0.0, 2e-5);
    eval::StageProfile p(stages);
    const int frames = 500;
    for (int k = 0; k < frames; ++k) {
      double w = 1000.0 + 0.01 * k;
      const bool in_tail = k % 50 == 7;
      // Stages reported out of order, in pieces, as the three nodelets do.
      std::vector<double> walls;
      for (std::size_t s = 0; s < stages.size(); ++s) {
        walls.push_back(w);
        w += 1e-4 + std::abs(jitter(rng)) + (in_tail && s == slow ? extra : 0.0);
      }
      for (std::size_t s = stages.size(); s-- > 0;) ASSERT_TRUE(p.add(k, stages[s], walls[s]));
      if (k % 10 == 0) p.addFullFrameSearches(k, 2);
    }
    p.add(frames + 1, stages[0], 2000.0);  // a frame that never got further
    const eval::StageSummary s = p.summary();
    EXPECT_EQ(s.frames, frames);
    EXPECT_EQ(s.incomplete, 1);
    EXPECT_EQ(s.full_frame_frames, frames / 10);
    ASSERT_EQ(s.intervals.size(), stages.size() - 1);
    EXPECT_GE(s.tail_frames, 5);
    EXPECT_LE(s.tail_frames, 10);
    std::size_t worst = 0;
    for (std::size_t i = 0; i < s.intervals.size(); ++i) {
      EXPECT_EQ(s.intervals[i].from, stages[i]);
      EXPECT_NEAR(s.intervals[i].p50, 1e-4, 1e-4);
      if (s.intervals[i].tail_mean > s.intervals[worst].tail_mean) worst = i;
    }
    EXPECT_EQ(worst, slow) << "extra " << extra << " s in " << stages[slow];
    EXPECT_NEAR(s.intervals[slow].max, extra + 1e-4, 1e-4);
    EXPECT_NEAR(s.total_max, 7e-4 + extra, 3e-4);
    EXPECT_NE(s.table().find(stages[slow] + " -> " + stages[slow + 1]), std::string::npos);
    EXPECT_NE(s.json().find("\"tail_mean_s\""), std::string::npos);
  }
}

}  // namespace
}  // namespace topspin
