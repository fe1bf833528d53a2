#include "topspin/estimation/bounce_detector.h"

#include <algorithm>
#include <cmath>

namespace topspin {
namespace rebound {

std::string validate(const BounceDetectorConfig& c) {
  if (!(c.max_contact_height > 0 && c.max_contact_height < 1))
    return "max_contact_height must be in (0, 1) m";
  if (c.settle_states < 1 || c.settle_states > 1000) return "settle_states must be in [1, 1000]";
  if (!(c.max_gap > 0 && c.max_gap < 10)) return "max_gap must be in (0, 10) s";
  return "";
}

BounceDetector::BounceDetector(const physics::Model& model, const BounceDetectorConfig& config)
    : prop_(model), config_(config) {}

void BounceDetector::reset() {
  phase_ = Phase::kIdle;
  settled_ = 0;
}

void BounceDetector::measure(const physics::BallState& s, bool spin_measured,
                             BounceSample* sample) {
  // Propagate the settled state back to the contact instant with the flight model.
  physics::BallState back = s;
  const double step = 0.002;
  const size_t bound = physics::stepBound(back.t - contact_.t, step, 4);
  for (size_t n = 0; n < bound && back.t - contact_.t > 1e-12; ++n) {
    const double h = std::min(step, back.t - contact_.t);
    const double t_before = back.t;
    back = prop_.rk4Step(back, -h);
    back.t = std::max(back.t, contact_.t);
    if (!(back.t < t_before)) break;  // t - h == t: the time cannot go back
  }
  sample->t = contact_.t;
  sample->position = contact_.p;
  sample->v_in = contact_.v;
  sample->w_in = contact_.w;
  sample->v_out = back.v;
  sample->w_out = back.w;
  sample->spin_out_valid = spin_measured;
  reset();
}

bool BounceDetector::add(const physics::BallState& s, int trajectory_id, bool spin_measured,
                         BounceSample* sample) {
  const bool finite = std::isfinite(s.t) && s.p.allFinite() && s.v.allFinite() && s.w.allFinite();
  if (!finite) {
    reset();
    return false;
  }
  if (phase_ != Phase::kIdle &&
      (trajectory_id != trajectory_id_ || s.t <= last_t_ || s.t - last_t_ > config_.max_gap))
    reset();
  trajectory_id_ = trajectory_id;
  last_t_ = s.t;
  const physics::Model& m = prop_.model();
  const double contact_z = m.table.surface_z + m.flight.ball.radius;

  if (phase_ == Phase::kSettling) {
    if (++settled_ < config_.settle_states) return false;
    measure(s, spin_measured, sample);
    return true;
  }

  if (s.v.z() < 0.0) {
    before_ = s;
    phase_ = Phase::kDescending;
    return false;
  }
  if (phase_ == Phase::kDescending && s.v.z() > 0.0 &&
      before_.p.z() - contact_z < config_.max_contact_height) {
    // Fly the last descending state to the table: the event gives the exact incident state.
    physics::FlyOptions opt;
    opt.dt = 0.001;
    opt.horizon = s.t - before_.t + 0.05;
    opt.max_bounces = 1;
    opt.hit_plane.enabled = false;
    opt.record = false;
    const physics::FlightResult r = prop_.fly(before_, opt);
    const physics::Event* e = r.firstBounce();
    if (e == nullptr || e->before.t > s.t + 0.02) {
      reset();
      return false;
    }
    contact_ = e->before;
    phase_ = Phase::kSettling;
    settled_ = 1;
    if (settled_ < config_.settle_states) return false;
    measure(s, spin_measured, sample);
    return true;
  }
  return false;
}

}  // namespace rebound
}  // namespace topspin
