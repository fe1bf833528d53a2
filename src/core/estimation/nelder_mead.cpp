#include "topspin/estimation/nelder_mead.h"

#include <algorithm>
#include <numeric>
#include <vector>

namespace topspin {
namespace estimation {

NelderMeadResult nelderMead(const std::function<double(const Eigen::VectorXd&)>& f,
                            const Eigen::VectorXd& x0, const Eigen::VectorXd& step,
                            const NelderMeadOptions& options) {
  const int n = static_cast<int>(x0.size());
  std::vector<Eigen::VectorXd> x(n + 1, x0);
  std::vector<double> fx(n + 1);
  NelderMeadResult res;
  for (int i = 0; i < n; ++i) x[i + 1][i] += step[i];
  for (int i = 0; i <= n; ++i) fx[i] = f(x[i]);
  res.evaluations = n + 1;
  std::vector<int> order(n + 1);
  for (res.iterations = 0; res.iterations < options.max_iterations; ++res.iterations) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return fx[a] < fx[b]; });
    const int best = order[0], worst = order[n], second = order[n - 1];
    double size = 0.0;
    for (int i = 0; i <= n; ++i) size = std::max(size, (x[i] - x[best]).cwiseAbs().maxCoeff());
    if (fx[worst] - fx[best] <= options.f_tolerance || size <= options.x_tolerance) break;
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
    for (int i = 0; i <= n; ++i)
      if (i != worst) centroid += x[i] / n;
    const Eigen::VectorXd xr = centroid + (centroid - x[worst]);  // reflection
    const double fr = f(xr);
    ++res.evaluations;
    if (fr < fx[best]) {
      const Eigen::VectorXd xe = centroid + 2.0 * (centroid - x[worst]);  // expansion
      const double fe = f(xe);
      ++res.evaluations;
      if (fe < fr) {
        x[worst] = xe;
        fx[worst] = fe;
      } else {
        x[worst] = xr;
        fx[worst] = fr;
      }
      continue;
    }
    if (fr < fx[second]) {
      x[worst] = xr;
      fx[worst] = fr;
      continue;
    }
    // Contraction, outside (toward the reflected point) or inside.
    const bool outside = fr < fx[worst];
    const Eigen::VectorXd xc =
        outside ? Eigen::VectorXd(centroid + 0.5 * (xr - centroid))
                : Eigen::VectorXd(centroid + 0.5 * (x[worst] - centroid));
    const double fc = f(xc);
    ++res.evaluations;
    if (fc < (outside ? fr : fx[worst])) {
      x[worst] = xc;
      fx[worst] = fc;
      continue;
    }
    for (int i = 0; i <= n; ++i) {  // shrink toward the best vertex
      if (i == best) continue;
      x[i] = x[best] + 0.5 * (x[i] - x[best]);
      fx[i] = f(x[i]);
      ++res.evaluations;
    }
  }
  const int best = static_cast<int>(std::min_element(fx.begin(), fx.end()) - fx.begin());
  res.x = x[best];
  res.f = fx[best];
  return res;
}

}  // namespace estimation
}  // namespace topspin
