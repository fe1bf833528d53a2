#include "topspin/eval/predict_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>

#include "topspin/eval/playback_score.h"

namespace topspin {
namespace eval {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

TrajectoryScore scoreTrajectory(const io::Trajectory& m, int frames, const io::Trajectory& pt,
                                const estimation::Prediction& pred, const Eigen::Matrix3d& R,
                                const Eigen::Vector3d& d, const physics::Model& model) {
  TrajectoryScore s;
  s.id = m.id;
  const double tN = m.t[frames - 1];
  for (int h = 0; h < 3; ++h) {
    const double target = tN + 0.1 * (h + 1);
    size_t best = 0;
    double gap = 1e9;
    for (size_t i = 0; i < pt.size(); ++i)
      if (std::abs(pt.t[i] - target) < gap) {
        gap = std::abs(pt.t[i] - target);
        best = i;
      }
    if (gap < 0.006) s.ahead_error[h] = (pt.p[best] - m.p[frames + best]).norm();
  }
  // Measured bounce: lowest sample after the observed window with 3 samples on each side.
  std::vector<double> t(m.t.begin(), m.t.end()), x, y, z;
  for (const auto& p : m.p) {
    const Eigen::Vector3d q = R * p + d;
    x.push_back(q.x());
    y.push_back(q.y());
    z.push_back(q.z());
  }
  const double contact = model.table.surface_z + model.flight.ball.radius;
  size_t k = 0;
  for (size_t i = frames; i + 1 < z.size(); ++i)
    if (z[i] <= z[i - 1] && z[i] < z[i + 1] && z[i] < contact + 0.06) {
      k = i;
      break;
    }
  if (k < 4 || k + 4 > z.size() || !pred.has_bounce) return s;
  const size_t a0 = k >= 5 ? k - 5 : 0;
  const double t0 = t[k];
  const Eigen::Vector3d before = eval::fitQuadratic(t, z, a0, k + 1, t0);
  const Eigen::Vector3d after = eval::fitQuadratic(t, z, k + 1, std::min(z.size(), k + 6), t0);
  // Meeting point of the two parabolas nearest the lowest sample.
  const Eigen::Vector3d diff = before - after;
  double tb = NAN;
  if (std::abs(diff[2]) > 1e-12) {
    const double disc = diff[1] * diff[1] - 4 * diff[2] * diff[0];
    if (disc >= 0) {
      const double r1 = (-diff[1] + std::sqrt(disc)) / (2 * diff[2]);
      const double r2 = (-diff[1] - std::sqrt(disc)) / (2 * diff[2]);
      tb = std::abs(r1) < std::abs(r2) ? r1 : r2;
    }
  } else if (std::abs(diff[1]) > 1e-12) {
    tb = -diff[0] / diff[1];
  }
  if (!std::isfinite(tb) || std::abs(tb) > 0.02) return s;
  const Eigen::Vector3d qx = eval::fitQuadratic(t, x, a0, k + 1, t0), qy = eval::fitQuadratic(t, y, a0, k + 1, t0);
  const Eigen::Vector2d measured(qx[0] + qx[1] * tb + qx[2] * tb * tb,
                                 qy[0] + qy[1] * tb + qy[2] * tb * tb);
  s.bounce_error = (pred.bounce.p.head<2>() - measured).norm();
  return s;
}

std::map<std::string, std::string> readClasses(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ":0: cannot open the file");
  std::map<std::string, std::string> out;
  std::string line;
  int id_col = -1, class_col = -1, lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(item);
    if (id_col < 0) {
      for (size_t i = 0; i < f.size(); ++i) {
        if (f[i] == "trajectory") id_col = static_cast<int>(i);
        if (f[i] == "spin_class") class_col = static_cast<int>(i);
      }
      if (id_col < 0 || class_col < 0)
        throw std::runtime_error(path + ":" + std::to_string(lineno) +
                                 ": needs the columns trajectory and spin_class");
      continue;
    }
    if (static_cast<int>(f.size()) > std::max(id_col, class_col)) out[f[id_col]] = f[class_col];
  }
  return out;
}

void writeScores(const std::string& path, const std::vector<TrajectoryScore>& scores,
                 const std::map<std::string, std::string>& classes) {
  std::ostringstream os;
  os.precision(6);
  os << "trajectory,class,bounce_error_m,error_0.1s_m,error_0.2s_m,error_0.3s_m\n";
  std::map<std::string, std::vector<const TrajectoryScore*>> groups;
  auto num = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string(); };
  for (const auto& s : scores) {
    const auto it = classes.find(s.id);
    const std::string c = it == classes.end() ? "all" : it->second;
    groups[c].push_back(&s);
    os << io::csvField(s.id) << ',' << c << ',' << num(s.bounce_error) << ',' << num(s.ahead_error[0]) << ','
       << num(s.ahead_error[1]) << ',' << num(s.ahead_error[2]) << '\n';
  }
  io::writeFileAtomic(path, os.str());
  std::printf("%-10s %4s %20s %14s %14s %14s\n", "class", "n", "bounce err mean/med",
              "0.1 s mean", "0.2 s mean", "0.3 s mean");
  for (const auto& g : groups) {
    std::vector<double> b, h[3];
    for (const auto* s : g.second) {
      if (std::isfinite(s->bounce_error)) b.push_back(s->bounce_error);
      for (int k = 0; k < 3; ++k)
        if (std::isfinite(s->ahead_error[k])) h[k].push_back(s->ahead_error[k]);
    }
    auto mean = [](const std::vector<double>& v) {
      double sum = 0;
      for (double x : v) sum += x;
      return v.empty() ? NAN : sum / v.size();
    };
    std::printf("%-10s %4zu %9.1f/%5.1f mm (%zu) %8.1f mm %11.1f mm %11.1f mm\n", g.first.c_str(),
                g.second.size(), 1e3 * mean(b), 1e3 * median(b), b.size(), 1e3 * mean(h[0]),
                1e3 * mean(h[1]), 1e3 * mean(h[2]));
  }
  std::printf("wrote %s\n", path.c_str());
}

}  // namespace eval
}  // namespace topspin
