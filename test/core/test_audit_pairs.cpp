// The audit's pair step (issue 15, docs/design/audit.md selection rule 3): two effects that
// are both needed while neither passes alone are named, both, when a round finds no single
// candidate; and the pair step names nothing on null data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "topspin/audit/audit.h"
#include "topspin/audit/hidden_effect.h"
#include "topspin/sim/effects.h"

namespace topspin {
namespace {

void show(const std::string& what, const audit::AuditReport& rep) {
  std::cout << what << " ->";
  for (const auto& f : rep.findings) std::cout << " " << f.effect;
  std::cout << " (" << rep.verdict << ", " << rep.seconds << " s)\n";
  for (size_t r = 0; r < rep.rounds.size(); ++r)
    for (const auto& s : rep.rounds[r])
      std::cout << "  round " << r + 1 << " " << s.effect << " " << s.rmse_m * 1e3 << " mm p "
                << s.p_value << (s.significant ? " *" : "") << "\n";
}

const audit::Finding* findingOf(const audit::AuditReport& rep, const std::string& e) {
  for (const auto& f : rep.findings)
    if (f.effect == e) return &f;
  return nullptr;
}

// 002's spin-axis-dependent coefficients (b of random size) hidden together with a small
// drag-level error (4-8 %, random sign), spin known: the spin-axis dependence alone cannot
// fit the level and the level alone cannot fit the dependence (worlds 40000 and 40030 of the
// bench missed spin_dependent_coefficients this way). Neither passes alone; the pair does.
TEST(AuditPairs, AMaskedPairIsNamedBothWhenNeitherPassesAlone) {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double b = 0.6 + U(rng);
  const double d = (0.04 + 0.04 * U(rng)) * (U(rng) < 0.5 ? -1.0 : 1.0);
  physics::Model truth = audit::experimentBase();
  sim::applyEffect(&truth, "spin_dependent_coefficients", b);
  sim::applyEffect(&truth, "drag", d);
  audit::ExperimentConfig cfg;
  cfg.shots = 20;
  cfg.seed = 20261223;
  const audit::AuditReport rep =
      audit::runAudit(audit::simulateExperiment(truth, cfg), audit::experimentBase());
  show("sdc b " + std::to_string(b) + ", drag " + std::to_string(d), rep);
  const audit::Finding* fs = findingOf(rep, "spin_dependent_coefficients");
  const audit::Finding* fd = findingOf(rep, "drag");
  ASSERT_NE(fs, nullptr);
  ASSERT_NE(fd, nullptr);
  // Named by the pair step: each carries the other, and in the round they were found no
  // single candidate was significant while the pair was.
  ASSERT_EQ(fs->labels.count("jointly_with"), 1u);
  EXPECT_EQ(fs->labels.at("jointly_with"), "drag");
  EXPECT_EQ(fd->labels.at("jointly_with"), "spin_dependent_coefficients");
  bool pair_round = false;
  for (const auto& round : rep.rounds) {
    bool pair_significant = false;
    for (const auto& s : round)
      if (s.significant && s.effect.find('+') != std::string::npos &&
          s.effect.find("spin_dependent_coefficients") != std::string::npos &&
          s.effect.find("drag") != std::string::npos)
        pair_significant = true;
    if (!pair_significant) continue;
    pair_round = true;
    for (const auto& s : round)
      if (s.effect.find('+') == std::string::npos) {
        EXPECT_FALSE(s.significant) << s.effect << " passed alone";
      }
  }
  EXPECT_TRUE(pair_round);
  // Named in order of their own gains, and nothing else named.
  double own_s = 0, own_d = 0;
  for (const auto& round : rep.rounds)
    for (const auto& s : round) {
      if (s.effect == "spin_dependent_coefficients") own_s = s.score;
      if (s.effect == "drag" && own_d == 0) own_d = s.score;
    }
  EXPECT_EQ(rep.findings.size(), 2u);
  EXPECT_EQ(rep.findings.front().effect,
            own_s >= own_d ? "spin_dependent_coefficients" : "drag");
  EXPECT_EQ(rep.verdict, "explained") << rep.verdict_reason;
  // The fitted sizes are the hidden ones.
  EXPECT_NEAR(fs->parameters.at("spin_dependent_coefficients.b_scale"), b, 0.15 * b);
  EXPECT_NEAR(fd->parameters.at("drag.scale_change"), d, 0.02);
}

// Null data from random bases with measured spin (every candidate of the vocabulary is
// tried): the pair step runs when the last round finds nothing and at least two candidates
// gain on balance, and must add nothing beyond the base-level findings.
TEST(AuditPairs, NullWorldsGetNoFindingFromThePairStep) {
  std::mt19937_64 rng(4711);
  int pairs_tried = 0;
  for (int k = 0; k < 2; ++k) {
    audit::WorldOptions wo;
    wo.hidden = "none";
    wo.spin_range = 2;  // 300 rad/s
    wo.spin_columns = 1;
    const audit::World w = audit::randomWorld(70000 + rng() % 100000, wo);
    audit::AuditOptions opt;
    opt.spin_noise = w.spin_noise;
    const audit::AuditReport rep =
        audit::runAudit(audit::simulateWorld(w, 18), audit::experimentBase(), opt);
    show(w.describe(), rep);
    EXPECT_EQ(audit::firstNamed(w, rep.findings), "none") << w.describe();
    for (const auto& f : rep.findings) {
      EXPECT_TRUE(audit::isBaseFinding(w, f.effect)) << f.effect << " in " << w.describe();
    }
    ASSERT_FALSE(rep.rounds.empty());
    // The last round found nothing: with two candidates or more gaining on balance, their
    // pairs were tried there (and none was significant).
    int positive = 0, tried = 0;
    for (const auto& s : rep.rounds.back()) {
      if (s.effect.find('+') != std::string::npos) {
        ++tried;
        EXPECT_FALSE(s.significant) << s.effect << " in " << w.describe();
      } else {
        positive += s.score > 0;
        EXPECT_FALSE(s.significant) << s.effect << " in " << w.describe();
      }
    }
    if (positive >= 2) {
      EXPECT_GT(tried, 0) << w.describe();
    }
    pairs_tried += tried;
  }
  // The step was exercised (else this test could not fail for it).
  EXPECT_GT(pairs_tried, 0);
}

}  // namespace
}  // namespace topspin
