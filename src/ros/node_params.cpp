#include "topspin/ros/node_params.h"

#include <exception>

#include "topspin/physics/setup.h"

namespace topspin {
namespace bridge {

bool loadModelParam(const std::string& name_or_path, physics::Model* model, std::string* error) {
  try {
    *model = physics::loadModel(name_or_path);
  } catch (const std::exception& e) {
    *error = std::string("parameter ~model: ") + e.what();
    return false;
  }
  return true;
}

bool loadModelParam(const std::string& name_or_path, const std::string& setup,
                    physics::Model* model, std::string* error) {
  if (!loadModelParam(name_or_path, model, error)) return false;
  try {
    model->table = physics::applySetup(physics::loadSetup(setup), model->table);
  } catch (const std::exception& e) {
    *error = std::string("parameter ~setup: ") + e.what();
    return false;
  }
  const std::string err = physics::validate(*model);
  if (!err.empty()) {
    *error = "parameter ~setup '" + setup + "': the model on it is invalid: " + err;
    return false;
  }
  return true;
}

}  // namespace bridge
}  // namespace topspin
