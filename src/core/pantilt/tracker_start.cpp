#include "topspin/pantilt/tracker_start.h"

namespace topspin {
namespace pantilt {

const char* toString(StartUse u) {
  switch (u) {
    case StartUse::kUse: return "use";
    case StartUse::kKeepCurrent: return "keep the arc in use";
    case StartUse::kDrop: return "drop";
  }
  return "drop";
}

StartUse judgeStart(const TrackerStart& next, const TrackerStart* current,
                    double max_velocity_sigma, const physics::Model& model) {
  if (current && next.state.t < current->state.t) return StartUse::kKeepCurrent;  // older
  const bool same_flight = current && next.trajectory_id == current->trajectory_id;
  if (!(next.velocity_sigma <= max_velocity_sigma))
    return same_flight ? StartUse::kKeepCurrent : StartUse::kDrop;
  const physics::TableGeometry& g = model.table;
  const physics::BallState& s = next.state;
  const bool through_contact = s.v.z() < 0 && s.p.z() < g.surface_z + model.flight.ball.radius &&
                               g.onSurface(s.p.x(), s.p.y());
  if (same_flight && through_contact) return StartUse::kKeepCurrent;
  return StartUse::kUse;
}

}  // namespace pantilt
}  // namespace topspin
