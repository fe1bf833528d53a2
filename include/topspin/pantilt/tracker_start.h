/// @file Which start state a pan-tilt tracker leads its head with: the filter's newest state
/// (or its prediction's start) replaces the one in use unless it is older, or its velocity σ is
/// above the tracker's limit, or it lies below the contact height still descending. A state
/// the tracker cannot use drops the arc in use only when it belongs to another flight (a new
/// trajectory id: the filter restarted on a new ball); in the same flight (the filter just took
/// a bounce and inflated its velocity σ for a frame or two, or took an observation just after
/// the contact as one before it) the arc in use, which flew through its predicted bounce, stays.
#pragma once

#include "topspin/physics/model.h"
#include "topspin/physics/types.h"

namespace topspin {
namespace pantilt {

/// A start state with what the tracker needs to judge it.
struct TrackerStart {
  physics::BallState state;   ///< table frame [m, m/s, rad/s], state.t [s]
  double velocity_sigma = 0;  ///< largest velocity σ over the axes [m/s]
  int trajectory_id = 0;      ///< the filter's flight id
};

enum class StartUse {
  kUse,          ///< the new start replaces the one in use
  kKeepCurrent,  ///< the arc in use stays
  kDrop,         ///< neither: no prediction until a usable start
};
const char* toString(StartUse u);

/// The decision for `next` given the start in use (`current`, or none). `max_velocity_sigma`
/// [m/s]; `model` gives the table and the ball radius (the contact height).
StartUse judgeStart(const TrackerStart& next, const TrackerStart* current,
                    double max_velocity_sigma, const physics::Model& model);

}  // namespace pantilt
}  // namespace topspin
