#include "topspin/tune/segment.h"

#include <cmath>

namespace topspin {
namespace tune {

const char* toString(SplitReason r) {
  switch (r) {
    case SplitReason::kGap: return "gap";
    case SplitReason::kRacketHit: return "racket_hit";
    case SplitReason::kNetHit: return "net_hit";
    case SplitReason::kLeftTable: return "left_table";
    default: return "end";
  }
}

int findBounce(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
               double radius, int* count) {
  int first = -1, n = 0;
  for (size_t k = 2; k + 2 < p.size(); ++k) {
    const double z = p[k].z();
    if (z > radius + 0.03) continue;
    if (!(p[k - 2].z() > z && p[k - 1].z() >= z && p[k + 1].z() >= z && p[k + 2].z() > z))
      continue;
    if (t[k + 2] - t[k - 2] <= 0) continue;
    if (first < 0) first = static_cast<int>(k);
    ++n;
    k += 2;
  }
  if (count) *count = n;
  return first;
}

namespace {

/// Mean horizontal x velocity over samples [a, b) [m/s].
double meanVx(const io::Trajectory& tr, size_t a, size_t b) {
  if (b <= a + 1) return 0.0;
  return (tr.p[b - 1].x() - tr.p[a].x()) / (tr.t[b - 1] - tr.t[a]);
}

void emit(const io::Trajectory& tr, size_t a, size_t b, SplitReason why, double radius,
          const SegmentOptions& opt, std::vector<Flight>* out, int* k) {
  if (b - a < opt.min_samples) return;
  Flight f;
  f.source = tr.id;
  f.end = why;
  f.data.id = tr.id + "#" + std::to_string((*k)++);
  f.data.t.assign(tr.t.begin() + static_cast<long>(a), tr.t.begin() + static_cast<long>(b));
  f.data.p.assign(tr.p.begin() + static_cast<long>(a), tr.p.begin() + static_cast<long>(b));
  f.data.spin = tr.has_spin ? tr.spin : Eigen::Vector3d::Zero();
  f.data.bounce_index = findBounce(f.data.t, f.data.p, radius, &f.bounces);
  out->push_back(f);
}

}  // namespace

std::vector<Flight> segmentFlights(const std::vector<io::Trajectory>& trajectories,
                                   const physics::Model& model, const SegmentOptions& opt) {
  const double r = model.rebound.radius, surface = model.table.surface_z;
  std::vector<Flight> out;
  for (const io::Trajectory& tr : trajectories) {
    size_t a = 0;
    int k = 0;
    for (size_t i = 1; i <= tr.size(); ++i) {
      if (i == tr.size()) {
        emit(tr, a, i, SplitReason::kEnd, r, opt, &out, &k);
        break;
      }
      if (tr.t[i] - tr.t[i - 1] > opt.max_gap) {
        emit(tr, a, i, SplitReason::kGap, r, opt, &out, &k);
        a = i;
        continue;
      }
      if (tr.p[i].z() < surface + r - opt.below_table) {
        // Left the table: keep what came before, skip until the ball is back above it.
        emit(tr, a, i, SplitReason::kLeftTable, r, opt, &out, &k);
        while (i < tr.size() && tr.p[i].z() < surface + r - opt.below_table) ++i;
        a = i;
        continue;
      }
      if (i < a + 3 || i + 3 > tr.size()) continue;
      const double before = meanVx(tr, i - 3, i), after = meanVx(tr, i, i + 3);
      // Net hit: at the net plane, below its top, the ball loses most of its v_x (or
      // bounces back off the net): the flight ends there.
      const Eigen::Vector3d& q = tr.p[i];
      const bool at_net = std::fabs(q.x()) <= r + opt.net_margin &&
                          std::fabs(q.y()) <= model.table.halfWidth() + model.table.net_overhang &&
                          q.z() <= surface + model.table.net_height + r;
      if (at_net && std::fabs(before) > opt.reverse_speed &&
          (before * after < 0 || std::fabs(after) < opt.net_speed_ratio * std::fabs(before))) {
        emit(tr, a, i, SplitReason::kNetHit, r, opt, &out, &k);
        // What falls from the net is no free flight from the table's side: skip it until the
        // ball moves clearly away from the net plane again.
        while (i + 1 < tr.size() && std::fabs(tr.p[i].x()) <= r + 2 * opt.net_margin) ++i;
        a = i;
        continue;
      }
      // Racket hit: away from the net, the mean v_x over 3 samples before and after i has
      // opposite signs (a bounce on the table keeps the sign of v_x).
      if (before * after < 0 && std::fabs(before) > opt.reverse_speed &&
          std::fabs(after) > opt.reverse_speed) {
        emit(tr, a, i, SplitReason::kRacketHit, r, opt, &out, &k);
        a = i;
      }
    }
  }
  return out;
}

std::vector<Flight> preBounceFlights(const std::vector<Flight>& flights,
                                     const physics::Model& model, size_t min_samples,
                                     double clearance) {
  const double low = model.table.surface_z + model.rebound.radius + clearance;
  std::vector<Flight> out;
  for (const Flight& f : flights) {
    const audit::FitData& d = f.data;
    const size_t end = d.bounce_index >= 0 ? static_cast<size_t>(d.bounce_index) : d.size();
    Flight g = f;
    g.data.t.clear();
    g.data.p.clear();
    for (size_t k = 0; k < end; ++k) {
      if (d.p[k].z() < low) {
        if (!g.data.t.empty()) break;  // the flight phase ends where it comes down to the table
        continue;
      }
      g.data.t.push_back(d.t[k]);
      g.data.p.push_back(d.p[k]);
    }
    g.data.bounce_index = -1;
    g.bounces = 0;
    if (g.data.size() >= min_samples) out.push_back(std::move(g));
  }
  return out;
}

}  // namespace tune
}  // namespace topspin
