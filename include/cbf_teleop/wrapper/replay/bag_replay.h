// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/replay/replay_types.h"

// The offline replay of rectifier_node on a bag (rectifier_replay): BagReplay reads the bag,
// picks the configuration and runs the replay engine on them (the parts: see replay_types.h).

namespace cbf_teleop {
namespace wrapper {

/// Re-runs rectifier_node offline on a bag, without a ROS master: the same core calls in the
/// same order with the same times as RectifierNode::step(), so that a bag recorded from the
/// node reproduces its commands bit for bit, and a changed configuration or core shows where it
/// first differs.
///
/// How a recorded tick k (a ~status message) is replayed:
///  * Time: t = header.stamp of the status (the node's `now`).
///  * Poses: the node had fused poses_fused poses so far, the last with header.seq pose_seq;
///    the ones it fused since the previous tick are the last (difference of the counts) bag
///    messages up to that seq. More in the bag than that means the node's subscriber queue
///    dropped the oldest while it was stalled, as roscpp does, and they are skipped too.
///  * Joystick: the joy_received_this_tick messages ending at joy_seq, each decoded with
///    mapJoystick() as the callback does (invalid ones dropped, buttons OR-ed, the latest kept),
///    with the recorded joy_receive_stamp as receive time.
///  * The state: StateSource::kEstimator fuses the poses into a StateEstimator and predicts by
///    latency_compensation_s, as the node does; this needs every pose the node fused, from its
///    start, in the bag. kRecorded takes the estimate the status carries (the same doubles). kAuto
///    picks kEstimator when the bag has that history, else kRecorded (a recorder started after
///    the mocap; the estimator's own parameters are then not checked), and falls back to
///    kRecorded from the tick on which the bag lacks a pose the node fused.
///  * Start: at the node's first tick (tick 0) from fresh objects; or, when the bag starts later,
///    ticks are missing or the recorder lost joystick messages the node got, at the next tick at
///    which the node was DISARMED and its inputs are in the bag: nothing the supervisor or the
///    rectifier remembers then matters except the last joystick reading (the arm button's edge),
///    which is replayed into a fresh supervisor first. Ticks before such a point are skipped
///    (ReplayReport::skipped_ticks, notes). Missing ticks or joystick messages while the node was
///    not disarmed cannot be reconstructed: a mismatch ("ticks", "inputs.joy").
///  * Compared per tick, bit for bit: the mode and the command (roll, pitch, yaw rate, thrust
///    PWM), and with kEstimator the estimate (position, velocity, yaw, tilt); each recorded
///    cmd_vel is checked against the replayed Twists nearby in bag time (by value: −0 = +0).
/// Without ~status the ticks are synthesised at node.rate_hz from the first message, and the
/// inputs are those the recorder had received by each tick (bag time); nothing is compared.
/// Restarts of the node in the bag (the tick counter going back) start a new session.
/// The bag's messages of the topics above are held in memory (~100 bytes each).
class BagReplay {
 public:
  explicit BagReplay(ReplayOptions options);
  ~BagReplay();
  BagReplay(const BagReplay&) = delete;
  BagReplay& operator=(const BagReplay&) = delete;

  /// Reads the bag into memory (only the topics above) and loads the configuration. Returns
  /// kNone, or the error with errorMessage() set.
  ReplayError load();
  const std::string& errorMessage() const;

  /// After load(): the configuration of the (first) session, and its barrier names.
  const NodeConfig& config() const;
  /// The parameter tree (YAML text) config() was loaded from.
  const std::string& configText() const;
  std::vector<std::string> barrierNames() const;
  bool hasStatus() const;
  bool hasTruth() const;

  /// Replays every tick, giving each row to `on_row` (may be null). Precondition: load() was
  /// kNone. Call once.
  ReplayReport run(const std::function<void(const ReplayRow&)>& on_row);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wrapper
}  // namespace cbf_teleop
