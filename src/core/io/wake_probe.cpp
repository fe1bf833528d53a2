#include "topspin/io/wake_probe.h"

namespace topspin {
namespace io {

WakeProbe::WakeProbe() : thread_(&WakeProbe::run, this) {}

WakeProbe::~WakeProbe() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void WakeProbe::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || pinged_ > answered_; });
    // The first instruction after the wait: the wake-up is over (the mutex is reacquired as
    // part of it, as every callback-queue hand-over reacquires its queue's mutex).
    const Clock::time_point now = Clock::now();
    if (stop_) return;
    woke_ = now;
    answered_ = pinged_;
    done_.notify_all();
  }
}

double WakeProbe::ping(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  // A probe thread still late from an earlier ping is waited for first (not measured).
  if (!done_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                      [this] { return answered_ == pinged_; }))
    return -1.0;
  ++pinged_;
  const long mine = pinged_;
  sent_ = Clock::now();
  lock.unlock();
  wake_.notify_one();
  lock.lock();
  if (!done_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                      [this, mine] { return answered_ >= mine; }))
    return -1.0;
  return std::chrono::duration<double>(woke_ - sent_).count();
}

}  // namespace io
}  // namespace topspin
