/// @file io::WakeProbe: the platform's thread wake-up latency, measured in place (issue 16,
/// the idle latency tail). A probe thread sleeps on a condition variable; ping() wakes it and
/// returns how long it took from the notify to the probe thread running (steady clock). No ROS,
/// no callback queue, no work in between: the bare cost of waking a sleeping thread, the very
/// step each hand-over of the image pipeline (publish -> callback in another thread) makes.
/// Run beside the pipeline (BallSimulator pings once per frame, between frames), it tells a
/// tail that is the platform's (the probe is as slow as the hand-overs) from one that is the
/// pipeline's (the probe is fast, the hand-overs are slow: queueing behind other callbacks).
/// The probe thread inherits the scheduling of the thread that constructs the probe.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace topspin {
namespace io {

class WakeProbe {
 public:
  WakeProbe();
  ~WakeProbe();
  WakeProbe(const WakeProbe&) = delete;
  WakeProbe& operator=(const WakeProbe&) = delete;

  /// Wakes the probe thread and waits (at most `timeout_s`) until it ran: the seconds from the
  /// notify to the probe thread's first instruction after its wait; negative on a timeout
  /// (the probe thread did not run in time; the next ping waits for it again).
  double ping(double timeout_s = 0.1);

 private:
  void run();
  using Clock = std::chrono::steady_clock;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  bool stop_ = false;
  long pinged_ = 0, answered_ = 0;  ///< pings sent, pings the probe thread ran for
  Clock::time_point sent_, woke_;
  std::thread thread_;
};

}  // namespace io
}  // namespace topspin
