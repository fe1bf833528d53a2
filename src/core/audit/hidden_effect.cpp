#include "topspin/audit/hidden_effect.h"

namespace topspin {
namespace audit {

physics::Model experimentBase() {
  physics::Model m = physics::preset("topspin");
  physics::FlightParams& f = m.flight;
  const double pi = 3.14159265358979323846, r = f.ball.radius, mass = f.ball.mass;
  // The inverse of sim::applyEffect's conversion: k_d = ρ S a_D / 2m, k_m = ρ V a_M / m
  // (002 eq 1 with cos φ terms dropped).
  f.k_d = 0.5 * f.rho * pi * r * r / mass * f.a_D;
  f.k_m = f.rho * (4.0 / 3.0 * pi * r * r * r) / mass * f.a_M;
  f.aero = physics::AeroKind::kConstant;
  m.name = "audit_experiment_base";
  return m;
}

std::vector<io::Trajectory> simulateExperiment(const physics::Model& truth,
                                               const ExperimentConfig& config) {
  sim::ShotConfig shots;
  shots.shots = config.shots;
  shots.seed = config.seed;
  shots.speed_min = 4.0;
  shots.speed_max = 14.0;
  shots.spin_min = 0.0;
  shots.spin_max = 500.0;
  shots.spin_axes = "any";
  sim::MeasurementConfig meas;
  meas.rate_hz = config.rate_hz;
  meas.noise_sigma = config.noise_sigma;
  std::vector<io::Trajectory> out;
  for (auto& s : sim::simulate(shots, meas, truth)) out.push_back(std::move(s.measured));
  return out;
}

}  // namespace audit
}  // namespace topspin
