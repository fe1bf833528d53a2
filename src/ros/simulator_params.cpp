#include "topspin/ros/simulator_params.h"

namespace topspin {
namespace bridge {

void declare(SimulatorParams* p, ParamSet* s) {
  s->add("model", &p->model);
  s->add("setup", &p->setup);
  s->add("frame", &p->frame);
  s->add("shots", &p->shots.shots, 0, 1000000);
  s->add("seed", &p->seed, 0, 2147483647);
  s->add("speed_min", &p->shots.speed_min, 0.5, 40.0, "m/s");
  s->add("speed_max", &p->shots.speed_max, 0.5, 40.0, "m/s");
  s->add("spin_min", &p->shots.spin_min, 0.0, 2000.0, "rad/s");
  s->add("spin_max", &p->shots.spin_max, 0.0, 2000.0, "rad/s");
  s->add("spin_axes", &p->shots.spin_axes, {"any", "topback", "none"});
  s->add("serve_fraction", &p->shots.serve_fraction, 0.0, 1.0, "-");
  s->add("rate_hz", &p->measurement.rate_hz, 1.0, 10000.0, "Hz");
  s->add("noise_sigma", &p->measurement.noise_sigma, 0.0, 0.5, "m");
  s->add("drop_prob", &p->measurement.drop_prob, 0.0, 0.99, "-");
  s->add("outlier_prob", &p->measurement.outlier_prob, 0.0, 0.99, "-");
  s->add("outlier_sigma", &p->measurement.outlier_sigma, 0.0, 5.0, "m");
  s->add("tail_s", &p->measurement.tail_s, 0.0, 1.0, "s");
  s->add("gap_s", &p->gap_s, 0.0, 60.0, "s");
  s->add("start_delay", &p->start_delay, 0.0, 60.0, "s");
  s->add("wait_for_start", &p->wait_for_start);
  s->add("publish_spin", &p->publish_spin);
  // May be empty (no camera frames); a non-empty path is checked when it is opened.
  s->add("cameras_file", &p->cameras_file, {}, true);
  s->add("render_images", &p->render_images);
  s->add("render_pantilt", &p->render_pantilt);
  s->add("return_lead", &p->returns.lead, 0.0, 2.0, "s");
  s->add("return_angle_sigma", &p->returns.angle_sigma, 0.0, 0.5, "rad");
  s->add("return_speed_sigma", &p->returns.speed_sigma, 0.0, 5.0, "m/s");
}

void simulatorConfigs(const SimulatorParams& p, sim::ShotConfig* shots,
                      sim::ReturnExecutionConfig* returns) {
  *shots = p.shots;
  shots->seed = static_cast<std::uint64_t>(p.seed);
  *returns = p.returns;
  returns->seed = static_cast<std::uint64_t>(p.seed) * 7919ULL + 11;
}

}  // namespace bridge
}  // namespace topspin
