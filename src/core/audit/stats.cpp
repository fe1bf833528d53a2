#include "topspin/audit/stats.h"

#include <algorithm>
#include <cmath>

namespace topspin {
namespace audit {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
  return v[m];
}
}  // namespace

double estimateNoise(const std::vector<io::Trajectory>& trajectories) {
  std::vector<double> d3;
  for (const auto& tr : trajectories) {
    if (tr.size() < 5) continue;
    std::vector<double> dt;
    for (size_t k = 1; k < tr.size(); ++k) dt.push_back(tr.t[k] - tr.t[k - 1]);
    const double h = median(dt);
    for (size_t k = 3; k < tr.size(); ++k) {
      bool even = true;
      for (size_t j = k - 2; j <= k; ++j)
        even = even && std::abs(tr.t[j] - tr.t[j - 1] - h) < 0.2 * h;
      if (!even) continue;
      const Eigen::Vector3d v = tr.p[k] - 3.0 * tr.p[k - 1] + 3.0 * tr.p[k - 2] - tr.p[k - 3];
      for (int i = 0; i < 3; ++i) d3.push_back(v[i]);
    }
  }
  if (d3.empty()) return 0.0;
  const double med = median(d3);
  for (double& x : d3) x = std::abs(x - med);
  return 1.4826 * median(d3) / std::sqrt(20.0);
}

double wilcoxonGreater(const std::vector<double>& d) {
  std::vector<std::pair<double, int>> a;  // |d|, sign
  for (double x : d)
    if (x != 0.0 && std::isfinite(x)) a.emplace_back(std::abs(x), x > 0 ? 1 : -1);
  const size_t n = a.size();
  if (n < 5) return 1.0;
  std::sort(a.begin(), a.end());
  // Mid-ranks, doubled so that tied ranks (i + 1 + j) / 2 stay integers.
  std::vector<long> rank2(n);
  double w_plus = 0.0, tie_term = 0.0;
  long w2_plus = 0, total2 = 0;
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j < n && a[j].first == a[i].first) ++j;
    const long r2 = static_cast<long>(i + 1 + j);  // twice the mean of ranks i+1..j
    for (size_t k = i; k < j; ++k) {
      rank2[k] = r2;
      total2 += r2;
      if (a[k].second > 0) {
        w_plus += 0.5 * static_cast<double>(r2);
        w2_plus += r2;
      }
    }
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  if (n <= kWilcoxonExactMax) {
    // Exact permutation distribution of W+ given the ranks (ties included): under H0 every
    // rank's sign is + or - with probability 1/2 independently, so P(W+ = w) is a
    // convolution over the ranks (dynamic programming over doubled sums, at most
    // n (n + 1) entries). The normal approximation below is conservative by orders of
    // magnitude in the far tail (n = 20, all positive: 4.8e-5 against the exact 2^-20).
    std::vector<double> p(static_cast<size_t>(total2) + 1, 0.0);
    p[0] = 1.0;
    long reach = 0;
    for (size_t k = 0; k < n; ++k) {
      const long r2 = rank2[k];
      for (long s = reach; s >= 0; --s) {
        const double v = p[static_cast<size_t>(s)];
        if (v == 0.0) continue;
        p[static_cast<size_t>(s + r2)] += 0.5 * v;
        p[static_cast<size_t>(s)] = 0.5 * v;
      }
      reach += r2;
    }
    double tail = 0.0;
    for (long s = w2_plus; s <= total2; ++s) tail += p[static_cast<size_t>(s)];
    return std::min(1.0, tail);
  }
  const double nn = static_cast<double>(n);
  const double mean = nn * (nn + 1) / 4.0;
  const double var = nn * (nn + 1) * (2 * nn + 1) / 24.0 - tie_term / 48.0;
  if (var <= 0) return 1.0;
  const double z = (w_plus - mean - 0.5) / std::sqrt(var);  // continuity correction
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

double lag1Autocorrelation(const std::vector<std::vector<double>>& series) {
  double num = 0.0, den = 0.0;
  for (const auto& s : series) {
    if (s.size() < 3) continue;
    double mean = 0.0;
    for (double x : s) mean += x;
    mean /= static_cast<double>(s.size());
    for (size_t k = 0; k < s.size(); ++k) {
      den += (s[k] - mean) * (s[k] - mean);
      if (k > 0) num += (s[k] - mean) * (s[k - 1] - mean);
    }
  }
  return den > 0 ? num / den : 0.0;
}

int detectBounce(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
                 double sigma) {
  (void)t;
  const int n = static_cast<int>(p.size());
  const double drop = 4.0 * std::max(sigma, 1e-4);
  for (int k = 3; k + 3 < n; ++k) {
    const double z = p[static_cast<size_t>(k)].z();
    bool minimum = true;
    for (int j = k - 2; j <= k + 2; ++j)
      if (p[static_cast<size_t>(j)].z() < z) minimum = false;
    if (!minimum) continue;
    if (p[static_cast<size_t>(k - 3)].z() - z > drop && p[static_cast<size_t>(k + 3)].z() - z > drop)
      return k;
  }
  return -1;
}

bool measuredBouncePoint(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
                         int k, double* t_bounce, Eigen::Vector3d* point) {
  const int n = static_cast<int>(p.size());
  if (k < 4 || k + 4 >= n) return false;
  // Which side the minimum sample belongs to: the side whose line passes closer to it.
  auto line = [&](int a, int b, double* c0, double* c1, int axis) {
    double st = 0, stt = 0, sq = 0, stq = 0, m = 0;
    for (int j = a; j <= b; ++j) {
      const double tt = t[static_cast<size_t>(j)] - t[static_cast<size_t>(k)];
      const double q = p[static_cast<size_t>(j)][axis];
      st += tt;
      stt += tt * tt;
      sq += q;
      stq += tt * q;
      m += 1;
    }
    const double det = m * stt - st * st;
    *c1 = det > 0 ? (m * stq - st * sq) / det : 0.0;
    *c0 = (sq - *c1 * st) / m;
  };
  double a0, a1, b0, b1;
  line(k - 4, k - 1, &a0, &a1, 2);
  line(k + 1, k + 4, &b0, &b1, 2);
  if (!(a1 < 0 && b1 > 0)) return false;
  const double tau = (b0 - a0) / (a1 - b1);
  *t_bounce = t[static_cast<size_t>(k)] + tau;
  Eigen::Vector3d q;
  for (int axis = 0; axis < 2; ++axis) {
    double c0, c1;
    line(k - 4, k - 1, &c0, &c1, axis);
    q[axis] = c0 + c1 * tau;
  }
  q.z() = a0 + a1 * tau;
  *point = q;
  return true;
}

}  // namespace audit
}  // namespace topspin
