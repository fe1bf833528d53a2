#include "topspin/ros/prediction_reconfigure.h"

namespace topspin {
namespace bridge {

std::vector<std::string> applyReconfigure(topspin::PredictionConfig* c, PredictionParams* p) {
  ParamSet set;
  declare(p, &set);
  std::vector<std::string> refused;
  auto take = [&](const char* name, const XmlRpc::XmlRpcValue& v) {
    const std::string err = set.set(name, v);
    if (!err.empty()) refused.push_back(err);
  };
  take("gate_chi2", XmlRpc::XmlRpcValue(c->gate_chi2));
  take("accel_noise", XmlRpc::XmlRpcValue(c->accel_noise));
  take("spin_noise", XmlRpc::XmlRpcValue(c->spin_noise));
  take("hit_plane_axis", XmlRpc::XmlRpcValue(c->hit_plane_axis));
  take("hit_plane_value", XmlRpc::XmlRpcValue(c->hit_plane_value));
  take("horizon", XmlRpc::XmlRpcValue(c->horizon));
  // What is in use, refused values replaced by the kept ones.
  c->gate_chi2 = p->ekf.gate_chi2;
  c->accel_noise = p->ekf.accel_noise;
  c->spin_noise = p->ekf.spin_noise;
  c->hit_plane_axis = p->hit_plane_axis;
  c->hit_plane_value = p->request.plane.value;
  c->horizon = p->request.horizon;
  return refused;
}

}  // namespace bridge
}  // namespace topspin
