// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/background_service_call.h"

#include <ros/ros.h>
#include <std_srvs/Empty.h>

#include <utility>

namespace cbf_teleop {
namespace wrapper {
namespace {

std::int64_t steadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

BackgroundServiceCall::BackgroundServiceCall(std::string resolved_name, double check_period_s)
    : name_(std::move(resolved_name)), period_(check_period_s) {
  thread_ = std::thread(&BackgroundServiceCall::run, this);
}

BackgroundServiceCall::~BackgroundServiceCall() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void BackgroundServiceCall::request() {
  if (requested_.exchange(true)) return;
  requested_ns_ = steadyNs();
  wake_.notify_all();
}

double BackgroundServiceCall::secondsSinceRequest() const {
  if (!requested_.load()) return -1.0;
  return 1e-9 * static_cast<double>(steadyNs() - requested_ns_.load());
}

void BackgroundServiceCall::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    lock.unlock();
    // Nothing may escape this thread (std::terminate would take the node, and its zero thrust,
    // down): a ros::Exception counts as a failed call, retried at the next period.
    try {
      const bool exists = ros::service::exists(name_, false);
      exists_ = exists;
      checked_ = true;
      if (requested_ && state_ != State::kAnswered) {
        if (!exists) {
          state_ = State::kNoService;
        } else {
          state_ = State::kCalling;
          std_srvs::Empty srv;
          state_ = ros::service::call(name_, srv) ? State::kAnswered : State::kFailed;
        }
      }
    } catch (const ros::Exception&) {
      checked_ = true;
      if (requested_ && state_ != State::kAnswered) state_ = State::kFailed;
    }
    lock.lock();
    // Woken early by request() (call now) or the destructor.
    const bool pending = requested_ && state_ == State::kIdle;
    if (!pending)
      wake_.wait_for(lock, period_,
                     [this] { return stop_ || (requested_ && state_ == State::kIdle); });
  }
}

const char* toString(BackgroundServiceCall::State state) {
  switch (state) {
    case BackgroundServiceCall::State::kIdle:
      return "";
    case BackgroundServiceCall::State::kCalling:
      return "calling";
    case BackgroundServiceCall::State::kAnswered:
      return "answered";
    case BackgroundServiceCall::State::kFailed:
      return "failed (retrying)";
    case BackgroundServiceCall::State::kNoService:
      return "no such service (retrying)";
  }
  return "unknown";
}

}  // namespace wrapper
}  // namespace cbf_teleop
