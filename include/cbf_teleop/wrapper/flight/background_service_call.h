// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace cbf_teleop {
namespace wrapper {

/// A std_srvs/Empty service called on a thread of its own, and watched for existence: the control
/// loop must never wait for crazyflie_server, whose `emergency` service answers only once its
/// vehicle is connected (a blocking call would stall the control loop). The thread checks every
/// `check_period_s` whether the service exists; after request() it calls it, and calls again each
/// period while the service is missing or the call fails, until one call is answered.
class BackgroundServiceCall {
 public:
  /// Where the call stands.
  enum class State : std::uint8_t {
    kIdle = 0,   ///< Not requested.
    kCalling,    ///< The call is under way (the server has not answered).
    kAnswered,   ///< The server answered.
    kFailed,     ///< The last call failed; retried each period.
    kNoService,  ///< Requested, but the service does not exist; retried each period.
  };

  /// `resolved_name`: the service's global name. Starts the thread.
  explicit BackgroundServiceCall(std::string resolved_name, double check_period_s = 1.0);
  /// Stops the thread. A call still waiting for its answer returns once ROS shuts down, so destroy
  /// this after ros::shutdown() or when no call can be pending.
  ~BackgroundServiceCall();
  BackgroundServiceCall(const BackgroundServiceCall&) = delete;
  BackgroundServiceCall& operator=(const BackgroundServiceCall&) = delete;

  /// Starts the call (once; later requests do nothing). Returns at once.
  void request();
  State state() const { return state_.load(); }
  /// Whether the service existed at the last check; false until the first check.
  bool exists() const { return exists_.load(); }
  bool checked() const { return checked_.load(); }  ///< The first check is done.
  /// Seconds (steady clock) since request(), or a negative value before it.
  double secondsSinceRequest() const;
  const std::string& name() const { return name_; }

 private:
  void run();

  const std::string name_;
  const std::chrono::duration<double> period_;
  std::atomic<State> state_{State::kIdle};
  std::atomic<bool> exists_{false};
  std::atomic<bool> checked_{false};
  std::atomic<bool> requested_{false};
  std::atomic<std::int64_t> requested_ns_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;  ///< Guarded by mutex_.
  std::thread thread_;
};

/// Static name of a state: "", "calling", "answered", "failed (retrying)", "no such service
/// (retrying)".
const char* toString(BackgroundServiceCall::State state);

}  // namespace wrapper
}  // namespace cbf_teleop
