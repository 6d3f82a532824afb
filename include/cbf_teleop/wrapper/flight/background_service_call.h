// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace cbf_teleop {
namespace wrapper {

/// A service called on a thread of its own, and watched for existence: the control loop must
/// never wait for crazyflie_server, which answers its vehicle's services (`emergency`,
/// `update_params`) only once its connection set-up is done. The thread checks every
/// `check_period_s` whether the service exists; after request() it calls it, and calls again
/// each period while the service is missing or the call fails, until one call is answered.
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

  /// Makes one call of the service named by its argument; true when it was answered. May throw
  /// ros::Exception (counted as a failed call).
  using Call = std::function<bool(const std::string& resolved_name)>;

  /// A std_srvs/Empty service. `resolved_name`: its global name. Starts the thread.
  explicit BackgroundServiceCall(std::string resolved_name, double check_period_s = 1.0);
  /// A service of any type, called by `call`.
  BackgroundServiceCall(std::string resolved_name, Call call, double check_period_s);
  /// Stops the thread. A call still waiting for its answer returns once ROS shuts down, so destroy
  /// this after ros::shutdown() or when no call can be pending.
  ~BackgroundServiceCall();
  BackgroundServiceCall(const BackgroundServiceCall&) = delete;
  BackgroundServiceCall& operator=(const BackgroundServiceCall&) = delete;

  /// Starts the call (once until reset(); later requests do nothing). Returns at once.
  void request();
  /// Forgets the request and its answer: state() is kIdle until the next request(), and a call
  /// still under way counts for nothing when it returns (it belonged to the old request).
  void reset();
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
  const Call call_;
  const std::chrono::duration<double> period_;
  std::atomic<State> state_{State::kIdle};
  std::atomic<bool> exists_{false};
  std::atomic<bool> checked_{false};
  std::atomic<bool> requested_{false};
  std::atomic<std::uint64_t> generation_{0};  ///< Counts reset()s: which request a call serves.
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
