#include "topspin/sim/live_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace topspin {
namespace sim {

namespace {
constexpr int kBatch = 20;

physics::BallState shifted(physics::BallState s, double dt) {
  s.t += dt;
  return s;
}
}  // namespace

LiveScene::LiveScene(const physics::Model& model, const ShotConfig& shots,
                     const MeasurementConfig& meas, double gap_s, double t0)
    : model_(model), shots_(shots), meas_(meas), gap_s_(gap_s), rng_(shots.seed * 7919 + 17) {
  std::string err = validate(meas_);
  if (err.empty() && shots_.shots < 0) err = "shots must be >= 0";
  if (err.empty() && !(gap_s_ >= 0 && std::isfinite(gap_s_))) err = "gap must be >= 0 s";
  if (!err.empty()) throw std::runtime_error(err);
  ShotConfig probe = shots_;
  probe.shots = 1;
  err = validate(probe);
  if (!err.empty()) throw std::runtime_error(err);
  next_start_ = t0;
}

void LiveScene::startShot(double start) {
  ++index_;
  const int in_batch = index_ % kBatch;
  if (in_batch == 0) {
    ShotConfig c = shots_;
    c.shots = kBatch;
    c.seed = shots_.seed + 1000003ULL * static_cast<std::uint64_t>(index_ / kBatch);
    batch_ = generateShots(c, model_);
  }
  char id[32];
  std::snprintf(id, sizeof(id), "shot-%03d", index_);
  const ShotTruth rel = flyShot(id, batch_[in_batch], model_, -model_.table.halfLength());
  start_ = start;
  // Dense truth from launch to the end of observation, for interpolation at any instant.
  double t_end = rel.flight.final_state.t;
  if (rel.has_hit) t_end = std::min(t_end + meas_.tail_s, rel.hit.before.t + meas_.tail_s);
  std::vector<double> times;
  for (double t = 0.0; t <= t_end + grid_dt_; t += grid_dt_) times.push_back(t);
  physics::Propagator prop(model_);
  grid_ = prop.statesAt(rel.initial, times, 0.0005);
  end_ = start_ + t_end;
  next_start_ = end_ + gap_s_;
  truth_ = rel;
  truth_.initial = shifted(rel.initial, start_);
  truth_.bounce.before = shifted(rel.bounce.before, start_);
  truth_.bounce.after = shifted(rel.bounce.after, start_);
  truth_.hit.before = shifted(rel.hit.before, start_);
  truth_.hit.after = shifted(rel.hit.after, start_);
  truth_.flight.samples.clear();
  for (auto& e : truth_.flight.events) {
    e.before = shifted(e.before, start_);
    e.after = shifted(e.after, start_);
  }
  truth_.flight.final_state = shifted(rel.flight.final_state, start_);
  fresh_ = true;
}

physics::BallState LiveScene::trueStateAt(double t) const {
  const double rel = std::max(0.0, t - start_);
  const size_t i = std::min(grid_.size() - 2, static_cast<size_t>(rel / grid_dt_));
  const physics::BallState& a = grid_[i];
  const physics::BallState& b = grid_[i + 1];
  const double f = std::clamp((rel - a.t) / (b.t - a.t), 0.0, 1.0);
  physics::BallState s;
  s.t = t;
  s.p = (1 - f) * a.p + f * b.p;
  s.v = (1 - f) * a.v + f * b.v;
  s.w = (1 - f) * a.w + f * b.w;
  // A bounce inside the cell: velocity and spin jump there, so they are the side's, not a
  // blend (a blended spin at the frame next to the bounce scored a correct pre-bounce brand
  // spin against a value neither before nor after it: NEES 1 400).
  for (const physics::Event& e : truth_.flight.events) {
    const double te = e.before.t - start_;
    if (te > a.t && te <= b.t) {
      const physics::BallState& side = rel < te ? a : b;
      s.v = side.v;
      s.w = side.w;
      break;
    }
  }
  return s;
}

LiveFrame LiveScene::frameAt(double t) {
  t = std::max(t, last_t_);
  last_t_ = t;
  LiveFrame f;
  const bool counted = shots_.shots > 0;
  if (index_ < 0 || t > end_) {
    if (t < next_start_) {
      f.finished = counted && index_ + 1 >= shots_.shots;
      f.shot_index = index_;
      return f;
    }
    if (counted && index_ + 1 >= shots_.shots) {
      f.finished = true;
      f.shot_index = index_;
      return f;
    }
    startShot(t);
  }
  f.in_shot = true;
  f.new_shot = fresh_;
  fresh_ = false;
  f.shot_index = index_;
  f.truth = trueStateAt(t);
  // Every random number is drawn for every frame, so drops do not shift the noise stream.
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const Eigen::Vector3d noise(N(rng_), N(rng_), N(rng_));
  const Eigen::Vector3d outl(N(rng_), N(rng_), N(rng_));
  f.dropped = U(rng_) < meas_.drop_prob;
  f.outlier = U(rng_) < meas_.outlier_prob;
  f.measured = f.truth.p + meas_.noise_sigma * noise;
  if (f.outlier) f.measured += meas_.outlier_sigma * outl;
  return f;
}

}  // namespace sim
}  // namespace topspin
