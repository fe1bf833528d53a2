/// @file A complete ball model (flight + rebound + table) and its presets and YAML form.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "topspin/physics/flight_model.h"
#include "topspin/physics/table.h"
#include "topspin/physics/rebound_law.h"

namespace topspin {
namespace physics {

struct Model {
  std::string name = "topspin";
  FlightParams flight;
  rebound::ReboundParams rebound;
  TableGeometry table;
};

/// Thrown for an unknown preset or a bad model file; what() names the field (and file).
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// k_d = C_D ρ A / 2m  (001 eq 4, = 000 eq 7 with A = π D^2 / 4) [1/m].
double kdFromCd(double c_d, double rho, double mass, double radius);
/// k_m = C_M ρ r A / 2m (001 eq 4) [-].
double kmFromCm(double c_m, double rho, double mass, double radius);

/// Preset names: "topspin" (default, our own), "chen2010", "zhang2014", "nakashima2014".
std::vector<std::string> presetNames();
/// Returns the preset or throws ModelError.
Model preset(const std::string& name);
/// A preset name or a YAML file path; throws ModelError.
Model loadModel(const std::string& name_or_path);
/// Parses a model from YAML text; `source` names it in errors. Missing keys keep the
/// defaults of the `base` preset named by the optional `base:` key (default "topspin").
Model modelFromYaml(const std::string& text, const std::string& source = "<yaml>");
/// YAML text that modelFromYaml reads back to an identical model.
std::string modelToYaml(const Model& model);
/// "" when fine, else a sentence naming the bad field.
std::string validate(const Model& model);

}  // namespace physics
}  // namespace topspin
