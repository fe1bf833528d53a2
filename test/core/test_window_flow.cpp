// WindowFlow (the fit window's trajectory and Jacobians): positions equal the event-aware flow,
// Jacobians equal central differences (before and across a table bounce), and a window
// extended frame by frame at the same x(t_0) equals one evaluated from scratch.
#include <gtest/gtest.h>

#include <random>

#include "topspin/estimation/flight_dynamics.h"
#include "topspin/estimation/window_flow.h"
#include "topspin/physics/model.h"

using namespace topspin;
using namespace topspin::estimation;

namespace {

/// A shot toward -x with a random (seeded) spin that bounces about 0.25 s after the start.
State9 shot(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  State9 x;
  x << 1.2, 0.1 * U(rng), 0.45, -5.0 + 0.5 * U(rng), 0.3 * U(rng), 0.2,
      40.0 * U(rng), -150.0 + 50.0 * U(rng), 60.0 * U(rng);
  return x;
}

std::vector<double> frames(int n, double rate) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(0.3 + i / rate);
  return t;
}

}  // namespace

TEST(WindowFlow, PositionsAndJacobiansMatchTheFlowAndFiniteDifferences) {
  const physics::Model model = physics::preset("topspin");
  const DynamicsConstants c = dynamicsConstants(model.flight);
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const State9 x0 = shot(rng);
    const std::vector<double> t = frames(75, 150.0);  // 0.5 s: the bounce is inside
    WindowFlow wf(model, 0.01);
    wf.ensure(model, t, x0, true);
    ASSERT_EQ(wf.size(), t.size());
    EXPECT_GT(wf.bounces(), 0) << "the window should contain a bounce";
    State9 x = x0;
    for (size_t i = 1; i < t.size(); ++i) {
      x = flowWithBounces(model, c, x, t[i] - t[i - 1], 0.01);
      EXPECT_LT((wf.position(i) - x.head<3>()).norm(), 1e-12) << "sample " << i;
    }
    for (int k = 0; k < 9; ++k) {
      const double h = k < 6 ? 1e-6 : 1e-4;
      State9 a = x0, b = x0;
      a[k] += h;
      b[k] -= h;
      WindowFlow fa(model, 0.01), fb(model, 0.01);
      fa.ensure(model, t, a, false);
      fb.ensure(model, t, b, false);
      for (size_t i : {size_t(10), size_t(30), t.size() - 1}) {
        const Eigen::Vector3d fd = (fa.position(i) - fb.position(i)) / (2.0 * h);
        EXPECT_LT((wf.jacobian(i).col(k) - fd).norm(), 1e-4 * (1.0 + fd.norm()))
            << "sample " << i << " parameter " << k;
      }
    }
  }
}

TEST(WindowFlow, ExtendingFrameByFrameEqualsAFreshEvaluation) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937_64 rng(12);
  const State9 x0 = shot(rng);
  const std::vector<double> all = frames(70, 150.0);
  WindowFlow grown(model, 0.01);
  for (size_t n = 5; n <= all.size(); ++n)
    grown.ensure(model, std::vector<double>(all.begin(), all.begin() + n), x0, true);
  WindowFlow fresh(model, 0.01);
  fresh.ensure(model, all, x0, true);
  ASSERT_EQ(grown.size(), fresh.size());
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(grown.position(i), fresh.position(i));
    EXPECT_LT((grown.jacobian(i) - fresh.jacobian(i)).norm(), 1e-9);
  }
  // A different x(t_0) is evaluated from scratch, not appended to the old window.
  State9 x1 = x0;
  x1[3] += 0.1;
  grown.ensure(model, all, x1, true);
  fresh.ensure(model, all, x1, true);
  EXPECT_EQ(grown.position(all.size() - 1), fresh.position(all.size() - 1));
}
