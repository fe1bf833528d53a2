/// @file The audit's model extensions: each effect of the vocabulary (docs/design/contracts.md
/// section 8) as free parameters on top of a base model, and the base's rebound law as a candidate of its
/// family. Shared parameters are common to every trajectory (the law's coefficients, a drag
/// scale, a wind vector); latent parameters are per trajectory (the initial state, and the
/// spin when the data carry none).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "topspin/physics/model.h"

namespace topspin {
namespace audit {

/// The rebound-law family the audit selects from (docs/design/contracts.md section 8, `rebound_law`):
/// "sliding_rolling" (friction-limited sliding/rolling, ours: e, μ, speed slope),
/// "per_axis_restitution" (constant per-axis restitution, 000 eq 36-37 without offsets: k_t
/// for x and y, e for z; spin unchanged), "linear_001" (001 eq 20: b_x = b1.x = b2.x, e = -b3;
/// the spin terms kept at the base's or 001's values).
const std::vector<std::string>& lawNames();
/// Shared parameter names of a law ("" = the base's own law with its restitution only).
std::vector<std::string> lawParameterNames(const std::string& law);

/// A model under audit: a base model, its rebound law's coefficients fitted as the base's
/// shared parameters, and the accepted extensions in order.
/// How the fits differentiate a trajectory's predicted positions (audit/fit.h:
/// makeTrajectoryCost). Forward-mode automatic differentiation (through the flight law's RK4)
/// was measured faster than central differences and slower than forward differences
/// (docs/results/fit_derivatives.md), so by default it replaces the central ones only.
enum class Derivatives {
  kAutomatic,   ///< automatic where a block had central differences (tune), else forward ones
  kEverywhere,  ///< automatic in every block (the audit's too: slower; comparisons)
  kNumeric,     ///< finite differences in every block (the former way; comparisons)
};

/// "automatic", "everywhere" or "numeric" (the CLI's --derivatives); false when unknown.
bool parseDerivatives(const std::string& s, Derivatives* d);

struct ModelSpec {
  physics::Model base;            ///< the "current" model (the simulation)
  bool spin_known = true;         ///< trajectories carry their spin (CSV spin columns)
  /// Per-trajectory latent spin as part of the base (spin unknown, but the flight before the
  /// bounce supports a spin); `magnus` then is not a candidate (k_m and |ω| are one factor).
  bool latent_spin = false;
  /// The rebound law: "" keeps the base's law with its restitution as the one law parameter;
  /// otherwise one of lawNames(), all its coefficients shared parameters.
  std::string law;
  std::vector<std::string> effects;  ///< accepted extensions, in the order found
  /// The fits' derivatives (fit.h: makeTrajectoryCost; docs/results/fit_derivatives.md).
  Derivatives derivatives = Derivatives::kAutomatic;

  /// True when the spin is a per-trajectory latent (latent_spin, or spin unknown and
  /// `magnus` accepted: tune's form).
  bool latentSpin() const;
  /// Number of law parameters at the front of θ.
  int lawDim() const;
  /// Size of the shared parameter vector θ: the law's + each effect's.
  int sharedDim() const;
  /// Per-trajectory latent size: 6 (p0, v0) [+ 3 spin when latentSpin()].
  int latentDim() const;
  /// θ at the base model (no effect): the starting point of a fit.
  std::vector<double> initialShared() const;
  /// Parameter names, one per entry of θ ("restitution", "drag.scale_change", "wind.x", ...).
  std::vector<std::string> sharedNames() const;
  /// The model for θ (size sharedDim()).
  physics::Model model(const double* theta) const;
  /// Index of the first entry of `effect` in θ, or -1.
  int offsetOf(const std::string& effect) const;
  /// This spec plus one more effect.
  ModelSpec with(const std::string& effect) const;
  /// Lower/upper bound of θ[i].
  void bounds(int i, double* lo, double* hi) const;
  /// True when θ carries a map of the measured spin (`spin_measurement_frame` or the
  /// internal `spin_scale`; spin_known specs only).
  bool mapsSpin() const;
  /// The measured spin -> flight spin map N(θ): s R(r) with `spin_measurement_frame`
  /// (rotation vector r [rad], signed scale s: s < 0 is a sign convention), s I with
  /// `spin_scale` (s >= 0: a C_M mismatch), the identity otherwise.
  Eigen::Matrix3d spinMap(const double* theta) const;
};

/// Shared parameters an effect adds (0 for `magnus` with unknown spin: its parameters are the
/// per-trajectory latent spin; 4 for `spin_measurement_frame`: a rotation vector and a signed
/// scale of the measured spin; 1 for the internal `spin_scale`, the audit's scale-alone
/// competitor of the frame).
int effectSharedDim(const std::string& effect, bool spin_known);
/// Per-trajectory latent parameters an effect adds (3 for `magnus` with unknown spin).
int effectLatentDim(const std::string& effect, bool spin_known);
/// True for the effects that act through the ball's spin (docs/design/contracts.md section 8: named only
/// when the flight before the bounce supports the spin): magnus, spin_decay,
/// spin_dependent_coefficients, bounce_spin_friction.
bool isSpinEffect(const std::string& effect);
/// True when the effect can act on the data at all: spin effects need known spin or a latent
/// spin first; bounce_spin_friction and restitution_speed_dependence need a law with μ and a
/// speed slope (the base's friction law, not yet fitted as "sliding_rolling").
bool effectApplicable(const ModelSpec& spec, const std::string& effect);
/// Lower/upper bounds of one shared parameter of an effect (index within the effect).
void effectBounds(const std::string& effect, int index, double* lo, double* hi);

}  // namespace audit
}  // namespace topspin
