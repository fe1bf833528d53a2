/// @file One entry point over every estimator (ours, EKF, Chen 000, Nakashima 002) and the spin
/// sources of `topspin predict` (none, given, estimate), shared by the CLI and the benchmarks.
#pragma once

#include <string>

#include "topspin/estimation/estimate.h"
#include "topspin/estimation/spin_evidence.h"
#include "topspin/physics/model.h"

namespace topspin {
namespace estimation {

enum class Method { kOurs, kEkf, kChen, kNakashima };
enum class SpinSource { kNone, kGiven, kEstimate };

const char* toString(Method m);
const char* toString(SpinSource s);
/// "ours", "ekf", "chen", "nakashima"; false when unknown.
bool parseMethod(const std::string& s, Method* m);
/// "none", "given", "estimate"; false when unknown.
bool parseSpinSource(const std::string& s, SpinSource* s_out);

struct MethodOptions {
  Method method = Method::kOurs;
  SpinSource spin = SpinSource::kEstimate;
  Eigen::Vector3d given_spin = Eigen::Vector3d::Zero();  ///< [rad/s] for SpinSource::kGiven
  double noise_sigma = 0.002;  ///< position noise σ per axis [m]
  /// Optional, off by default (ours with SpinSource kEstimate): a Gaussian prior on ω with
  /// this mean and covariance (e.g. learnt by `topspin tune --learn-spin-prior`).
  bool use_spin_prior = false;
  Eigen::Vector3d spin_prior_mean = Eigen::Vector3d::Zero();          ///< [rad/s]
  Eigen::Matrix3d spin_prior_covariance = Eigen::Matrix3d::Identity();  ///< [(rad/s)^2]
  /// Ours with SpinSource kEstimate: keep the estimated spin only when the window supports it
  /// against the prior mean (spin_evidence.h); false: the free MAP fit alone.
  bool spin_evidence = true;
  /// How (spin_evidence.h): hard (the chi-square test, default), soft or soft-laplace (the
  /// model average with evidence weights).
  SpinRule spin_rule = SpinRule::kHard;
  /// The rule's "no spin" model at ω = 0 (default) or at the prior mean (SpinEvidenceConfig).
  bool spin_null_at_zero = true;
};

/// Fewest samples the method needs.
size_t minimumSamples(const MethodOptions& options);

/// Estimates the state at the last observation with the chosen method. Chen and Nakashima
/// always estimate the spin (their papers' methods); with SpinSource kGiven or kNone their
/// spin is replaced by the given one or zero and the state kept.
TrajectoryEstimate estimateWith(const Observations& obs, const physics::Model& model,
                                const MethodOptions& options);

}  // namespace estimation
}  // namespace topspin
