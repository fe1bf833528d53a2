#include "topspin/eval/filter_bounce_score.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "topspin/estimation/flight_dynamics.h"
#include "topspin/physics/propagator.h"
#include "topspin/eval/prediction_score.h"
#include "topspin/io/json_number.h"

namespace topspin {
namespace eval {

int FilterBounceSummary::bouncesWithGating() const {
  int n = 0;
  for (const auto& b : bounces) n += b.gated > 0;
  return n;
}

int FilterBounceSummary::bouncesRestarted() const {
  int n = 0;
  for (const auto& b : bounces) n += b.restarted;
  return n;
}

int FilterBounceSummary::bouncesByHypothesis() const {
  int n = 0;
  for (const auto& b : bounces) n += b.hypothesis;
  return n;
}

std::vector<double> FilterBounceSummary::positionErrorsAt(int k) const {
  std::vector<double> out;
  for (const auto& b : bounces)
    if (k >= 1 && k <= static_cast<int>(b.position_error.size()))
      out.push_back(b.position_error[k - 1]);
  return out;
}

std::vector<double> FilterBounceSummary::velocityErrorsAt(int k) const {
  std::vector<double> out;
  for (const auto& b : bounces)
    if (k >= 1 && k <= static_cast<int>(b.velocity_error.size()))
      out.push_back(b.velocity_error[k - 1]);
  return out;
}

std::vector<double> FilterBounceSummary::velocitySigmasAt(int k) const {
  std::vector<double> out;
  for (const auto& b : bounces)
    if (k >= 1 && k <= static_cast<int>(b.velocity_sigma.size()))
      out.push_back(b.velocity_sigma[k - 1]);
  return out;
}

std::vector<double> FilterBounceSummary::positionErrorsAll() const {
  std::vector<double> out;
  for (const auto& b : bounces) out.insert(out.end(), b.position_error.begin(), b.position_error.end());
  return out;
}

std::string FilterBounceSummary::table() const {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof(line),
                "shots %d, observations %d, gated %d, restarts inside a shot %d\n"
                "bounces %zu: with a gated observation in the %d frames after %d, restarted %d, "
                "kept by a bounce hypothesis %d (filter: %d accepted in %d searches)\n",
                shots, observations, gated, restarts, bounces.size(), frames_after,
                bouncesWithGating(), bouncesRestarted(), bouncesByHypothesis(), hypotheses,
                searches);
  os << line;
  os << "frame after contact | position error median / p90 [mm] | velocity error median / p90 [m/s]"
        " | velocity sigma (largest axis) median / p90 [m/s]\n";
  for (int k = 1; k <= frames_after; ++k) {
    const auto p = positionErrorsAt(k), v = velocityErrorsAt(k), sv = velocitySigmasAt(k);
    if (p.empty()) continue;
    std::snprintf(line, sizeof(line), "%19d | %14.1f / %-14.1f | %13.3f / %-15.3f | %11.3f / %.3f\n",
                  k, 1e3 * quantile(p, 0.5), 1e3 * quantile(p, 0.9), quantile(v, 0.5),
                  quantile(v, 0.9), quantile(sv, 0.5), quantile(sv, 0.9));
    os << line;
  }
  const auto all = positionErrorsAll();
  std::snprintf(line, sizeof(line), "frames 1-%d: position error median %.1f mm, p90 %.1f mm, max %.1f mm\n",
                frames_after, 1e3 * quantile(all, 0.5), 1e3 * quantile(all, 0.9),
                1e3 * quantile(all, 1.0));
  os << line;
  return os.str();
}

std::string FilterBounceSummary::json() const {
  const auto pk = positionErrorsAt(error_frame), vk = velocityErrorsAt(error_frame);
  const auto all = positionErrorsAll();
  std::ostringstream os;
  os << "{\n"
     << "  \"shots\": " << shots << ",\n"
     << "  \"observations\": " << observations << ",\n"
     << "  \"gated\": " << gated << ",\n"
     << "  \"restarts\": " << restarts << ",\n"
     << "  \"bounces\": " << bounces.size() << ",\n"
     << "  \"bounces_with_gating\": " << bouncesWithGating() << ",\n"
     << "  \"bounces_restarted\": " << bouncesRestarted() << ",\n"
     << "  \"bounces_by_hypothesis\": " << bouncesByHypothesis() << ",\n"
     << "  \"hypotheses_accepted\": " << hypotheses << ",\n"
     << "  \"hypothesis_searches\": " << searches << ",\n"
     << "  \"frames_after\": " << frames_after << ",\n"
     << "  \"error_frame\": " << error_frame << ",\n"
     << "  \"position_error_at_frame_median_m\": " << io::jsonNumber(quantile(pk, 0.5)) << ",\n"
     << "  \"position_error_at_frame_p90_m\": " << io::jsonNumber(quantile(pk, 0.9)) << ",\n"
     << "  \"velocity_error_at_frame_median_mps\": " << io::jsonNumber(quantile(vk, 0.5)) << ",\n"
     << "  \"velocity_error_at_frame_p90_mps\": " << io::jsonNumber(quantile(vk, 0.9)) << ",\n"
     << "  \"position_error_after_median_m\": " << io::jsonNumber(quantile(all, 0.5)) << ",\n"
     << "  \"position_error_after_p90_m\": " << io::jsonNumber(quantile(all, 0.9)) << ",\n"
     << "  \"position_error_after_max_m\": " << io::jsonNumber(quantile(all, 1.0)) << "\n"
     << "}\n";
  return os.str();
}

FilterBounceSummary scoreFilterBounces(const std::vector<sim::SimulatedShot>& shots,
                                       const physics::Model& world,
                                       const physics::Model& filter_model,
                                       const FilterBounceConfig& config) {
  FilterBounceSummary out;
  out.frames_after = config.frames_after;
  out.error_frame = config.error_frame;
  const physics::Propagator truth_prop(world);
  const estimation::DynamicsConstants c = estimation::dynamicsConstants(filter_model.flight);
  const Eigen::Matrix3d R =
      Eigen::Matrix3d::Identity() * config.noise_sigma * config.noise_sigma;
  for (const sim::SimulatedShot& shot : shots) {
    const io::Trajectory& m = shot.measured;
    if (m.size() < 2) continue;
    ++out.shots;
    const std::vector<physics::BallState> truth = truth_prop.statesAt(shot.truth.initial, m.t, 0.001);
    std::vector<double> contacts;
    for (const auto& e : shot.truth.flight.events)
      if (e.type == physics::EventType::kTableBounce) contacts.push_back(e.before.t);
    std::vector<BounceRecord> recs(contacts.size());
    for (size_t b = 0; b < contacts.size(); ++b) {
      recs[b].shot = shot.truth.id;
      recs[b].bounce = static_cast<int>(b);
      recs[b].t_contact = contacts[b];
    }
    estimation::BallEkf ekf(filter_model, config.ekf);
    int last_id = -1;
    int hypotheses_before = 0;
    for (size_t i = 0; i < m.size(); ++i) {
      const estimation::UpdateResult r = ekf.addObservation(m.t[i], m.p[i], R);
      if (r == estimation::UpdateResult::kInvalid) continue;
      ++out.observations;
      const bool gated = r == estimation::UpdateResult::kGated;
      out.gated += gated;
      const bool restarted = last_id >= 0 && ekf.trajectoryId() != last_id;
      out.restarts += restarted;
      last_id = ekf.trajectoryId();
      const int hypotheses = ekf.counters().bounces_by_hypothesis;
      const bool by_hypothesis = hypotheses > hypotheses_before;
      hypotheses_before = hypotheses;
      // The bounce whose scored frames hold this one: the latest contact before it, if this is
      // among its first frames_after (and before the next contact).
      for (size_t b = 0; b < contacts.size(); ++b) {
        if (!(m.t[i] > contacts[b])) break;
        if (b + 1 < contacts.size() && m.t[i] > contacts[b + 1]) continue;
        BounceRecord& rec = recs[b];
        if (rec.frames >= config.frames_after) break;
        ++rec.frames;
        rec.gated += gated;
        rec.restarted = rec.restarted || restarted;
        rec.hypothesis = rec.hypothesis || by_hypothesis;
        // The filter's state extended to this frame (a gated frame leaves it at an older time).
        const physics::BallState s = ekf.state();
        estimation::State9 x = estimation::toState9(s);
        if (m.t[i] > s.t) x = estimation::flowWithBounces(filter_model, c, x, m.t[i] - s.t, 0.005);
        rec.position_error.push_back((x.segment<3>(0) - truth[i].p).norm());
        rec.velocity_error.push_back((x.segment<3>(3) - truth[i].v).norm());
        rec.velocity_sigma.push_back(
            std::sqrt(ekf.covariance().block<3, 3>(estimation::kVx, estimation::kVx)
                          .diagonal().maxCoeff()));
        break;
      }
    }
    out.hypotheses += ekf.counters().bounces_by_hypothesis;
    out.searches += ekf.counters().hypothesis_searches;
    for (auto& rec : recs)
      if (rec.frames > 0) out.bounces.push_back(rec);
  }
  return out;
}

}  // namespace eval
}  // namespace topspin
