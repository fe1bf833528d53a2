#include "topspin/io/stamp_gate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace topspin {
namespace io {

std::string StampGateConfig::check() const {
  auto bad = [](double v) { return !std::isfinite(v) || v <= 0.0; };
  if (bad(max_future_s)) return "max_future_s must be finite and > 0";
  if (bad(order_reset_s)) return "order_reset_s must be finite and > 0";
  if (bad(max_lag_s)) return "max_lag_s must be finite and > 0";
  // A stamp up to max_future_s ahead is accepted; a reset threshold below that would let every
  // slightly early stamp restart the order check of the stream behind it.
  if (order_reset_s <= max_future_s) return "order_reset_s must be above max_future_s";
  return "";
}

StampGate::Result StampGate::check(double stamp, double now) {
  Result r;
  if (!std::isfinite(stamp) || stamp <= 0.0) {
    r.verdict = Verdict::kNonFinite;
    ++n_non_finite_;
    return r;
  }
  // now <= 0: no clock yet (sim time before the first /clock): no future or lag check.
  const bool have_clock = std::isfinite(now) && now > 0.0;
  r.lag = have_clock ? now - stamp : 0.0;
  if (have_clock && stamp > now + config_.max_future_s) {
    r.verdict = Verdict::kFuture;
    ++n_future_;
    return r;
  }
  if (have_last_) {
    const bool clock_back = have_clock && now < last_now_;
    const bool jump = std::abs(stamp - last_stamp_) > config_.order_reset_s;
    if (clock_back || jump) {
      r.reset = true;
      ++n_resets_;
    } else if (!(stamp > last_stamp_)) {
      r.verdict = Verdict::kNotAfter;
      ++n_order_;
      return r;
    }
  }
  have_last_ = true;
  last_stamp_ = stamp;
  if (have_clock) last_now_ = now;
  ++n_accepted_;
  if (r.lag > config_.max_lag_s) {
    r.lagging = true;
    ++n_lagging_;
  }
  if (r.lag > max_lag_) max_lag_ = r.lag;
  return r;
}

std::string StampGate::describe(const Result& r, double stamp, double now) const {
  char text[240];
  switch (r.verdict) {
    case Verdict::kAccepted:
      if (!r.lagging) return "";
      std::snprintf(text, sizeof(text),
                    "stamp %.6f is %.3f s behind the clock (%.6f; more than max_lag_s %.3f s)",
                    stamp, r.lag, now, config_.max_lag_s);
      return text;
    case Verdict::kNonFinite:
      return "stamp is not a positive finite time";
    case Verdict::kFuture:
      std::snprintf(text, sizeof(text),
                    "stamp %.6f is %.3f s ahead of the clock (%.6f; more than max_future_s "
                    "%.3f s): a wrong clock on the sender?",
                    stamp, -r.lag, now, config_.max_future_s);
      return text;
    case Verdict::kNotAfter:
      std::snprintf(text, sizeof(text),
                    "stamp %.6f is not after the last one (%.6f): stamps out of order or "
                    "duplicated",
                    stamp, last_stamp_);
      return text;
  }
  return "";
}

void FreshnessGate::observe(double stamp, double now, bool reset) {
  if (!std::isfinite(stamp) || !std::isfinite(now) || now <= 0.0) return;  // no clock yet
  const double inf = std::numeric_limits<double>::infinity();
  if (reset || now < last_now_) {
    min_prev_ = min_cur_ = inf;  // a new stream, or the clock went back: learn again
    bucket_start_ = now;
  }
  if (now - bucket_start_ > 0.5 * kBaselineWindowS) {
    min_prev_ = min_cur_;
    min_cur_ = inf;
    bucket_start_ = now;
  }
  last_now_ = now;
  min_cur_ = std::min(min_cur_, now - stamp);
}

bool FreshnessGate::fresh(double stamp, double now) {
  const bool have_clock = std::isfinite(now) && now > 0.0;
  last_lag_ = have_clock ? now - stamp : 0.0;
  const double base = baseline();
  last_excess_ = have_clock && std::isfinite(base) ? last_lag_ - std::min(base, last_lag_) : 0.0;
  // `!(excess <= bound)` is held: a NaN stamp or bound never gets through.
  const bool ok = std::isfinite(stamp) && std::isfinite(max_lag_s_) &&
                  (!have_clock || last_excess_ <= max_lag_s_);
  if (ok) {
    ++n_passed_;
    return true;
  }
  ++n_held_;
  if (std::isfinite(last_excess_) && last_excess_ > max_held_excess_)
    max_held_excess_ = last_excess_;
  return false;
}

}  // namespace io
}  // namespace topspin
