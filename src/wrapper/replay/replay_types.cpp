// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/replay_types.h"

namespace cbf_teleop {
namespace wrapper {

const char* toString(ReplayError error) {
  switch (error) {
    case ReplayError::kNone:
      return "none";
    case ReplayError::kMissingFile:
      return "missing file";
    case ReplayError::kCorruptBag:
      return "corrupt bag";
    case ReplayError::kMissingTopic:
      return "missing topic";
    case ReplayError::kWrongType:
      return "wrong message type";
    case ReplayError::kBadConfig:
      return "bad configuration";
    case ReplayError::kUnsupported:
      return "unsupported";
  }
  return "unknown";
}

}  // namespace wrapper
}  // namespace cbf_teleop
