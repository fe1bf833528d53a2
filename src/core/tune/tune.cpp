#include "topspin/tune/tune.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <Eigen/QR>
#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>

namespace topspin {
namespace tune {

bool parseObjective(const std::string& s, Objective* o) {
  if (s == "lsq") {
    *o = Objective::kLeastSquares;
  } else if (s == "minimax") {
    *o = Objective::kMinimax;
  } else {
    return false;
  }
  return true;
}

const char* toString(Objective o) { return o == Objective::kMinimax ? "minimax" : "lsq"; }

audit::ModelSpec specFor(const physics::Model& base, const TuneOptions& opt) {
  audit::ModelSpec spec;
  spec.base = base;
  spec.spin_known = opt.spin_known;
  spec.derivatives = opt.derivatives;
  auto want = [&](const char* n) {
    return std::find(opt.fit.begin(), opt.fit.end(), n) != opt.fit.end();
  };
  for (const auto& n : opt.fit)
    if (n != "e" && n != "kd" && n != "km" && n != "mu" && n != "g" && n != "slope" &&
        n != "table" && n != "sd")
      throw TuneError("unknown parameter '" + n +
                      "' to fit (known: e, kd, km, mu, g, slope, table, sd)");
  if (want("sd") && base.flight.aero != physics::AeroKind::kSpinAxisDependent)
    throw TuneError("sd (spin drag c_DS) needs a model with aero spin_axis_dependent");
  if (want("kd")) spec.effects.push_back("drag");
  // With spin unknown the Magnus effect is the per-flight latent spin (k_m and |ω| cannot
  // both be told apart from positions alone).
  if (!opt.spin_known || want("km")) spec.effects.push_back("magnus");
  if (want("mu")) spec.effects.push_back("bounce_spin_friction");
  if (want("g")) spec.effects.push_back("gravity_bias");
  if (want("slope")) spec.effects.push_back("restitution_speed_dependence");
  if (want("table")) spec.effects.push_back("table_offset");
  if (want("sd")) spec.effects.push_back("spin_drag");  // C_D += c_DS r|ω|/|u|
  return spec;
}

namespace {

/// Residuals of one flight for latent x and θ: per axis (power 2) or one per sample,
/// s (|e_k| / s)^(p/2) (power p > 2), the L_p continuation toward the minimax (audit/fit.h);
/// central differences where the automatic derivatives fall back.
ceres::CostFunction* makeCost(const audit::ModelSpec& spec, const audit::FitData& d,
                              double power, double scale) {
  return audit::makeTrajectoryCost(spec, d, d.size(), nullptr, power, scale, true);
}

void bound(const audit::ModelSpec& spec, ceres::Problem* pb, double* th) {
  pb->SetParameterLowerBound(th, 0, 0.3);
  pb->SetParameterUpperBound(th, 0, 1.1);
  int k = 1;
  for (const auto& e : spec.effects) {
    for (int i = 0; i < audit::effectSharedDim(e, spec.spin_known); ++i, ++k) {
      double lo, hi;
      audit::effectBounds(e, i, &lo, &hi);
      pb->SetParameterLowerBound(th, k, lo);
      pb->SetParameterUpperBound(th, k, hi);
    }
  }
}

/// Per-sample position errors of every flight [m].
std::vector<double> sampleErrors(const audit::ModelSpec& spec, const std::vector<double>& th,
                                 const std::vector<audit::Latent>& x,
                                 const std::vector<Flight>& f) {
  const physics::Model m = spec.model(th.data());
  std::vector<double> out;
  for (size_t i = 0; i < f.size(); ++i) {
    const auto pred = audit::predictPositions(spec, m, x[i].data(), f[i].data, f[i].data.size());
    for (size_t k = 0; k < pred.size(); ++k) out.push_back((pred[k] - f[i].data.p[k]).norm());
  }
  return out;
}

void minimax(const audit::ModelSpec& spec, const std::vector<Flight>& f,
             std::vector<audit::Latent>* x, std::vector<double>* th,
             const std::function<void(const std::string&)>& progress) {
  for (double p : {4.0, 8.0, 16.0, 32.0}) {
    const std::vector<double> err = sampleErrors(spec, *th, *x, f);
    const double s = std::max(1e-4, *std::max_element(err.begin(), err.end()));
    ceres::Problem pb;
    for (size_t i = 0; i < f.size(); ++i) {
      pb.AddResidualBlock(makeCost(spec, f[i].data, p, s), nullptr, (*x)[i].data(), th->data());
      audit::boundLatentSpin(spec, &pb, (*x)[i].data());
    }
    bound(spec, &pb, th->data());
    ceres::Solver::Options o;
    o.linear_solver_type = ceres::DENSE_SCHUR;
    o.max_num_iterations = 30;
    o.function_tolerance = 1e-10;
    // The latents (positions, velocities, spins of every flight) dominate |x|: Ceres' default
    // relative step tolerance (1e-8) stopped the continuation before its first step.
    o.parameter_tolerance = 1e-14;
    o.num_threads = 1;
    o.logging_type = ceres::SILENT;
    ceres::Solver::Summary sum;
    ceres::Solve(o, &pb, &sum);
    if (progress) {
      const std::vector<double> e2 = sampleErrors(spec, *th, *x, f);
      progress("minimax L_" + std::to_string(static_cast<int>(p)) + ": max error " +
               std::to_string(1e3 * *std::max_element(e2.begin(), e2.end())) + " mm");
    }
  }
}

/// σ̂² (JᵀJ)⁻¹ of θ from the plain residuals at the optimum: the Schur complement of the
/// latent block, C - Bᵀ A⁻¹ B, inverted by eigen-decomposition; a parameter that loads on a
/// (numerically) null direction gets NaN variance (not identifiable from these data).
Eigen::MatrixXd covariance(const audit::ModelSpec& spec, const std::vector<Flight>& f,
                           std::vector<audit::Latent>* x, std::vector<double>* th) {
  ceres::Problem pb;
  std::vector<double*> blocks;
  size_t m = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    pb.AddResidualBlock(makeCost(spec, f[i].data, 2.0, 1.0), nullptr, (*x)[i].data(),
                        th->data());
    blocks.push_back((*x)[i].data());
    m += 3 * f[i].data.size();
  }
  blocks.push_back(th->data());
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  double cost = 0;
  ceres::CRSMatrix crs;
  const int k = spec.sharedDim();
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(k, k, std::numeric_limits<double>::quiet_NaN());
  if (!pb.Evaluate(eo, &cost, nullptr, nullptr, &crs)) return out;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int c = crs.rows[static_cast<size_t>(r)]; c < crs.rows[static_cast<size_t>(r) + 1]; ++c)
      J(r, crs.cols[static_cast<size_t>(c)]) = crs.values[static_cast<size_t>(c)];
  const long n = crs.num_cols, nl = n - k;
  const double s2 = static_cast<long>(m) > n ? 2.0 * cost / static_cast<double>(static_cast<long>(m) - n) : 0.0;
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::MatrixXd A = H.topLeftCorner(nl, nl), B = H.topRightCorner(nl, k),
                        C = H.bottomRightCorner(k, k);
  const Eigen::MatrixXd S = C - B.transpose() * A.completeOrthogonalDecomposition().solve(B);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  const Eigen::VectorXd lam = es.eigenvalues();
  const Eigen::MatrixXd V = es.eigenvectors();
  const double lmax = lam.cwiseAbs().maxCoeff();
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(k, k);
  std::vector<bool> free(static_cast<size_t>(k), false);
  for (int j = 0; j < k; ++j) {
    if (!(lam(j) > 1e-12 * lmax)) {
      for (int i = 0; i < k; ++i)
        if (std::fabs(V(i, j)) > 0.05) free[static_cast<size_t>(i)] = true;
      continue;
    }
    cov += V.col(j) * V.col(j).transpose() / lam(j);
  }
  cov *= s2;
  for (int i = 0; i < k; ++i)
    if (free[static_cast<size_t>(i)]) cov.row(i).setConstant(NAN), cov.col(i).setConstant(NAN);
  return cov;
}

/// A robust start of one flight's latent under θ: the better of the audit's progressive fit
/// and a finer growth of the window (8 samples, x1.5 each step) from the first samples' state.
double startLatent(const audit::ModelSpec& spec, const std::vector<double>& th,
                   const audit::FitData& d, audit::Latent* x) {
  audit::Latent a;
  const double sa = audit::fitLatentProgressive(spec, th, d, &a, true);
  audit::Latent b = audit::initialLatent(spec, d);
  double sb = 0;
  for (size_t w = std::min<size_t>(8, d.size());; w = std::min(d.size(), w + w / 2)) {
    sb = audit::fitLatent(spec, th, d, w, &b);
    if (w == d.size()) break;
  }
  *x = sa <= sb ? a : b;
  return std::min(sa, sb);
}

/// RMS of each flight's block of `err` (flights in order) [m].
std::vector<double> perFlight(const std::vector<double>& err, const std::vector<Flight>& f) {
  std::vector<double> out;
  size_t a = 0;
  for (const auto& fl : f) {
    double s = 0;
    for (size_t k = 0; k < fl.data.size(); ++k) s += err[a + k] * err[a + k];
    a += fl.data.size();
    out.push_back(std::sqrt(s / static_cast<double>(std::max<size_t>(1, fl.data.size()))));
  }
  return out;
}

double rms(const std::vector<double>& e) {
  double s = 0;
  for (double v : e) s += v * v;
  return e.empty() ? 0.0 : std::sqrt(s / static_cast<double>(e.size()));
}

}  // namespace

TuneResult tuneModel(const std::vector<Flight>& all_flights, const physics::Model& base,
                     const TuneOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (all_flights.size() < opt.min_flights)
    throw TuneError("too few flights to tune: " + std::to_string(all_flights.size()) +
                    " (needs " + std::to_string(opt.min_flights) + ")");
  if (!(opt.exclude_factor >= 0.0) || !std::isfinite(opt.exclude_factor))
    throw TuneError("exclude_factor must be a finite number >= 0");
  // The model flight meets the net only where the data end at it: segmentFlights ends a
  // flight at a net hit, so a recorded flight never goes on past the net unless the ball
  // cleared it. The fit flies without the net; the tuned model keeps the setup's.
  physics::Model free = base;
  free.table.net = false;
  const audit::ModelSpec spec = specFor(free, opt);
  TuneResult r;
  std::vector<Flight> flights = all_flights;
  r.objective = opt.objective;
  r.theta = spec.initialShared();
  r.theta_names = spec.sharedNames();
  r.latents.resize(flights.size());
  auto say = [&](const std::string& s) {
    if (opt.progress) opt.progress(s);
  };

  // 1. Per-flight starts with θ at the base model (audit engine, progressive window).
  std::atomic<size_t> next{0}, done{0};
  std::vector<double> ssr(flights.size(), 0.0);
  auto work = [&]() {
    while (true) {
      const size_t i = next++;
      if (i >= flights.size()) break;
      ssr[i] = startLatent(spec, r.theta, flights[i].data, &r.latents[i]);
      const size_t d = ++done;
      if (opt.progress && (d % 5 == 0 || d == flights.size())) {
        const int bar = static_cast<int>(30 * d / flights.size());
        say("starts [" + std::string(static_cast<size_t>(bar), '#') +
            std::string(static_cast<size_t>(30 - bar), '.') + "] " + std::to_string(d) + "/" +
            std::to_string(flights.size()));
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < std::max(1, opt.threads); ++k) pool.emplace_back(work);
  for (auto& th : pool) th.join();

  const std::vector<audit::Latent> start_latents = r.latents;
  const std::vector<double> start_theta = r.theta;
  std::vector<size_t> index(flights.size());  // position of each fitted flight in all_flights
  for (size_t i = 0; i < index.size(); ++i) index[i] = i;

  // 2. Robust least squares, jointly (audit::fitJoint, Cauchy per flight), twice: the second
  // round restarts each latent from the first round's θ.
  auto joint = [&](const std::vector<Flight>& fl) {
    std::vector<int> all(fl.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    std::vector<audit::FitData> d;
    for (const auto& f : fl) d.push_back(f.data);
    for (int round = 0; round < 2; ++round) {
      say("joint robust least squares, round " + std::to_string(round + 1) + "/2");
      audit::fitJoint(spec, d, all, &r.latents, &r.theta, opt.sigma);
      // Each flight keeps the better of its continued latent and a fresh progressive start
      // under the new θ (a flight left in a wrong basin by the joint step is recovered).
      for (size_t i = 0; i < fl.size(); ++i) {
        audit::Latent cont = r.latents[i], fresh;
        const double a = audit::fitLatentProgressive(spec, r.theta, fl[i].data, &cont, false);
        const double b = startLatent(spec, r.theta, fl[i].data, &fresh);
        r.latents[i] = a <= b ? cont : fresh;
      }
    }
  };
  joint(flights);

  // 3. Flights the model cannot fly even with the shared parameters fitted to every flight
  // (a handful of them would otherwise dominate the objective): left out, each named with its
  // reason, and the shared fit redone without them from the base.
  if (opt.exclude_factor > 0.0) {
    const std::vector<double> fitted =
        perFlight(sampleErrors(spec, r.theta, r.latents, flights), flights);
    std::vector<double> finite;
    for (double v : fitted)
      if (std::isfinite(v)) finite.push_back(v);
    std::sort(finite.begin(), finite.end());
    const double med = finite.empty() ? 0.0 : finite[finite.size() / 2];
    const double limit = std::max(opt.exclude_factor * med, 10.0 * opt.sigma);
    std::vector<Flight> kept;
    std::vector<audit::Latent> kept_latents;
    std::vector<size_t> kept_index;
    for (size_t i = 0; i < flights.size(); ++i) {
      if (std::isfinite(fitted[i]) && fitted[i] <= limit) {
        kept.push_back(flights[i]);
        kept_latents.push_back(start_latents[i]);
        kept_index.push_back(i);
        continue;
      }
      char buf[320];
      std::snprintf(buf, sizeof(buf),
                    "the model cannot fly it: RMSE %.1f mm with the shared parameters fitted to "
                    "all flights, above the limit %.1f mm (%.3g x the median flight's %.1f mm, "
                    "at least 10 sigma); %d bounce(s), ends by %s",
                    1e3 * fitted[i], 1e3 * limit, opt.exclude_factor, 1e3 * med,
                    flights[i].bounces, toString(flights[i].end));
      r.excluded.push_back({flights[i].data.id,
                            std::isfinite(fitted[i]) ? std::string(buf)
                                                     : "no finite fit under the model",
                            fitted[i]});
    }
    if (!r.excluded.empty()) {
      if (kept.size() < opt.min_flights)
        throw TuneError("too few flights the model can fly: " + std::to_string(kept.size()) +
                        " of " + std::to_string(flights.size()) + " (needs " +
                        std::to_string(opt.min_flights) + "; " +
                        std::to_string(r.excluded.size()) + " excluded)");
      say("excluded " + std::to_string(r.excluded.size()) +
          " flight(s) the model cannot fly; fitting again without them");
      flights = std::move(kept);
      r.latents = kept_latents;
      index = std::move(kept_index);
      r.theta = start_theta;
      joint(flights);
    }
  }
  r.flights = flights;
  {
    // "Before": the base model (θ at its start) with each kept flight's own start.
    std::vector<audit::Latent> starts;
    for (size_t i : index) starts.push_back(start_latents[i]);
    const std::vector<double> before = sampleErrors(spec, start_theta, starts, flights);
    r.samples = before.size();
    r.rmse_before_m = rms(before);
    r.flight_rmse_before_m = perFlight(before, flights);
    r.max_err_before_m = *std::max_element(before.begin(), before.end());
  }
  if (opt.objective == Objective::kMinimax) minimax(spec, flights, &r.latents, &r.theta, say);

  say("covariance from the Jacobian at the optimum");
  r.theta_cov = covariance(spec, flights, &r.latents, &r.theta);
  r.model = spec.model(r.theta.data());
  r.model.table.net = base.table.net;
  r.model.name = base.name + "-tuned";
  const std::vector<double> after = sampleErrors(spec, r.theta, r.latents, flights);
  r.rmse_after_m = rms(after);
  r.flight_rmse_after_m = perFlight(after, flights);
  r.max_err_after_m = *std::max_element(after.begin(), after.end());
  std::vector<double> sorted = after;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  r.median_err_after_m = sorted[sorted.size() / 2];

  // Physical parameters: θ entries mapped through the spec (scales become k_d, k_m, ...).
  const bool constant = base.flight.aero == physics::AeroKind::kConstant;
  for (size_t k = 0; k < r.theta.size(); ++k) {
    const std::string& n = r.theta_names[k];
    const double sd = std::sqrt(std::max(0.0, r.theta_cov(static_cast<long>(k),
                                                           static_cast<long>(k))));
    const double sig = std::isfinite(r.theta_cov(static_cast<long>(k), static_cast<long>(k)))
                           ? sd
                           : std::numeric_limits<double>::quiet_NaN();
    Parameter p;
    if (n == "restitution") {
      p = {"restitution", base.rebound.restitution, r.theta[k], sig};
    } else if (n == "drag.scale_change") {
      const double b = constant ? base.flight.k_d : base.flight.a_D;
      p = {constant ? "k_d" : "a_D", b, b * (1 + r.theta[k]), b * sig};
    } else if (n == "magnus.scale_change") {
      const double b = constant ? base.flight.k_m : base.flight.a_M;
      p = {constant ? "k_m" : "a_M", b, b * (1 + r.theta[k]), std::fabs(b) * sig};
    } else if (n == "bounce_spin_friction.mu") {
      p = {"friction", base.rebound.friction, r.theta[k], sig};
    } else if (n == "gravity_bias.delta_g") {
      p = {"gravity", base.flight.gravity, base.flight.gravity + r.theta[k], sig};
    } else if (n == "spin_drag.c_DS") {
      p = {"c_DS", base.flight.c_DS, r.theta[k], sig};
    } else if (n == "table_offset.delta_z") {
      p = {"table_surface_z", base.table.surface_z, base.table.surface_z + r.theta[k], sig};
    } else {
      p = {"restitution_slope", base.rebound.restitution_slope,
           base.rebound.restitution_slope + r.theta[k], sig};
    }
    r.parameters.push_back(p);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace tune
}  // namespace topspin
