/// @file io::StampGate: the stamp check of one live input stream (observations, spin, one
/// camera's images), against the receiver's clock. Plain C++ (time as double seconds); the
/// nodelets pass ros::Time::now() (sim-time aware) as `now`.
///
/// Rules (issue 20, item 1: one future-stamped message must never freeze a stream):
///  - a non-finite or non-positive stamp is refused;
///  - a stamp more than `max_future_s` ahead of `now` is refused and never becomes "last";
///  - the order check (a stamp must be after the last accepted one) restarts when the stamp
///    jumps more than `order_reset_s` from the last one, either way (a new flight after a long
///    silence, a replay), or when the receiver's clock went back (a bag replayed with --clock);
///    the caller should then restart whatever state it keeps across messages;
///  - a stamp more than `max_lag_s` behind `now` is accepted but flagged (`lagging`).
#pragma once

#include <algorithm>
#include <limits>
#include <string>

namespace topspin {
namespace io {

struct StampGateConfig {
  double max_future_s = 0.5;   ///< refuse stamps further ahead of the clock than this [s]
  double order_reset_s = 2.0;  ///< a jump larger than this restarts the order check [s]
  double max_lag_s = 0.5;      ///< flag stamps further behind the clock than this [s]
  /// "" or the reason the configuration is unusable (non-finite, not positive,
  /// order_reset_s not above max_future_s).
  std::string check() const;
};

class StampGate {
 public:
  enum class Verdict {
    kAccepted,    ///< in order (or the first / first after a reset)
    kNonFinite,   ///< NaN, inf or <= 0 stamp
    kFuture,      ///< more than max_future_s ahead of the clock
    kNotAfter,    ///< not after the last accepted stamp (and within order_reset_s of it)
  };
  struct Result {
    Verdict verdict = Verdict::kAccepted;
    bool reset = false;    ///< accepted, and the order check restarted (new flight, replay)
    bool lagging = false;  ///< accepted, but more than max_lag_s behind the clock
    double lag = 0.0;      ///< now - stamp [s] (negative: ahead of the clock)
    bool accepted() const { return verdict == Verdict::kAccepted; }
  };

  StampGate() = default;
  explicit StampGate(const StampGateConfig& config) : config_(config) {}

  /// Checks `stamp` [s] received at receiver time `now` [s]; updates "last" only if accepted.
  Result check(double stamp, double now);
  /// One line naming what was wrong with a refused stamp (empty for an accepted one).
  std::string describe(const Result& r, double stamp, double now) const;

  void setConfig(const StampGateConfig& config) { config_ = config; }
  const StampGateConfig& config() const { return config_; }
  /// Forgets the last stamp (the next one is accepted as a first).
  void clear() { have_last_ = false; }
  bool haveLast() const { return have_last_; }
  double last() const { return last_stamp_; }

  // Counters since construction.
  long accepted() const { return n_accepted_; }
  long refusedFuture() const { return n_future_; }
  long refusedOrder() const { return n_order_; }
  long refusedNonFinite() const { return n_non_finite_; }
  long resets() const { return n_resets_; }
  long lagging() const { return n_lagging_; }
  double maxLag() const { return max_lag_; }  ///< largest lag of an accepted stamp [s]

 private:
  StampGateConfig config_;
  bool have_last_ = false;
  double last_stamp_ = 0.0;
  double last_now_ = 0.0;  ///< receiver clock at the last accepted stamp
  long n_accepted_ = 0, n_future_ = 0, n_order_ = 0, n_non_finite_ = 0, n_resets_ = 0,
       n_lagging_ = 0;
  double max_lag_ = 0.0;
};

/// The publication gate on the age of a result's input (issue 19). After a link outage TCP
/// delivers the held-up backlog at once; a prediction built on it describes a ball that has
/// moved on by up to the outage (1.1 s measured), and a consumer acting on the newest message
/// would act on it. So a result is published only while its input is late by at most
/// `max_lag_s` beyond the stream's usual lag: lag = now - stamp (`now` sim-time aware: the
/// nodelets pass ros::Time::now()), the usual lag = the smallest lag of the stream over the last
/// kBaselineWindowS (transport plus the clocks' offset). Relative to the usual lag, not to 0: a
/// replay or a sender whose clock is off lags by a constant and is not late (issue 20: a replay
/// stamped 100 s back is predicted); the clocks' offset has its own check (StampGate's
/// max_lag_s warning). The baseline restarts with the stream (observe(.., reset): StampGate's
/// reset, a replay or a new clock) and when the clock goes back; a silence (an outage) keeps it.
/// The input is still used (the filter catches up on it); only the result is held back, and
/// counted. Without a clock (now <= 0: sim time before the first /clock) nothing is held; a
/// non-finite stamp or bound is never fresh.
class FreshnessGate {
 public:
  static constexpr double kBaselineWindowS = 10.0;  ///< the usual lag's memory [s]

  explicit FreshnessGate(double max_lag_s = 0.1) : max_lag_s_(max_lag_s) {}
  void setMaxLag(double max_lag_s) { max_lag_s_ = max_lag_s; }
  double maxLagBound() const { return max_lag_s_; }

  /// Every accepted input of the stream (stamp, receiver time `now`), whether a result is built
  /// on it or not; `reset`: the stream restarted (the usual lag is learnt again).
  void observe(double stamp, double now, bool reset);
  /// True: publish a result built on input stamped `stamp` (observed before) at `now`. False:
  /// it is more than the bound later than the usual lag (held back, counted).
  bool fresh(double stamp, double now);
  double lastLag() const { return last_lag_; }      ///< now - stamp of the last fresh() [s]
  double lastExcess() const { return last_excess_; }  ///< its lateness beyond the usual lag [s]
  /// The usual lag (smallest over the window) [s]; +inf before any input.
  double baseline() const { return std::min(min_prev_, min_cur_); }

  long held() const { return n_held_; }      ///< results held back since construction
  long passed() const { return n_passed_; }  ///< results let through since construction
  double maxHeldExcess() const { return max_held_excess_; }  ///< largest lateness held [s]
  /// Held back since the last call (a diagnostics window); starts a new window.
  long takeWindow() {
    const long n = n_held_ - window_start_;
    window_start_ = n_held_;
    return n;
  }

 private:
  double max_lag_s_;
  // The windowed minimum of the lag as two half-window buckets (the previous one and the
  // current one, started at bucket_start_).
  double min_prev_ = std::numeric_limits<double>::infinity();
  double min_cur_ = std::numeric_limits<double>::infinity();
  double bucket_start_ = 0.0;
  double last_now_ = 0.0;
  double last_lag_ = 0.0, last_excess_ = 0.0;
  long n_held_ = 0, n_passed_ = 0, window_start_ = 0;
  double max_held_excess_ = 0.0;
};

}  // namespace io
}  // namespace topspin
