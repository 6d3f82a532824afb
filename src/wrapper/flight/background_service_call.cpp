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

bool callEmpty(const std::string& resolved_name) {
  std_srvs::Empty srv;
  return ros::service::call(resolved_name, srv);
}

}  // namespace

BackgroundServiceCall::BackgroundServiceCall(std::string resolved_name, double check_period_s)
    : BackgroundServiceCall(std::move(resolved_name), callEmpty, check_period_s) {}

BackgroundServiceCall::BackgroundServiceCall(std::string resolved_name, Call call,
                                             double check_period_s)
    : name_(std::move(resolved_name)), call_(std::move(call)), period_(check_period_s) {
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
  std::lock_guard<std::mutex> lock(mutex_);
  if (requested_.exchange(true)) return;
  requested_ns_ = steadyNs();
  wake_.notify_all();
}

void BackgroundServiceCall::reset() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++generation_;
  requested_ = false;
  state_ = State::kIdle;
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
    // A reset() while the call is under way makes its answer count for nothing.
    const std::uint64_t generation = generation_;
    const auto settle = [&](State state) {
      std::lock_guard<std::mutex> guard(mutex_);
      if (generation_ == generation && requested_) state_ = state;
    };
    try {
      const bool exists = ros::service::exists(name_, false);
      exists_ = exists;
      checked_ = true;
      if (requested_ && state_ != State::kAnswered) {
        if (!exists) {
          settle(State::kNoService);
        } else {
          settle(State::kCalling);
          settle(call_(name_) ? State::kAnswered : State::kFailed);
        }
      }
    } catch (const ros::Exception&) {
      checked_ = true;
      if (requested_ && state_ != State::kAnswered) settle(State::kFailed);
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
