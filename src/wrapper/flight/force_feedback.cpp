// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/force_feedback.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace cbf_teleop {
namespace wrapper {
namespace {

double clampIntensity(float v) { return std::isfinite(v) ? std::clamp<double>(v, 0.0, 1.0) : 0.0; }

std::uint16_t magnitude(double level) {
  return static_cast<std::uint16_t>(std::lround(std::clamp(level, 0.0, 1.0) * 0xFFFF));
}

}  // namespace

bool rumbleFromFeedback(const sensor_msgs::JoyFeedbackArray& msg, const RumbleLevels& previous,
                        RumbleLevels* levels) {
  *levels = previous;
  bool any = false;
  for (const sensor_msgs::JoyFeedback& f : msg.array) {
    if (f.type != sensor_msgs::JoyFeedback::TYPE_RUMBLE) continue;
    any = true;
    (f.id == 0 ? levels->strong : levels->weak) = clampIntensity(f.intensity);
  }
  return any;
}

ff_effect rumbleEffect(const RumbleLevels& levels, int id, int length_ms) {
  ff_effect e;
  std::memset(&e, 0, sizeof(e));
  e.type = FF_RUMBLE;
  e.id = static_cast<std::int16_t>(id);
  e.u.rumble.strong_magnitude = magnitude(levels.strong);
  e.u.rumble.weak_magnitude = magnitude(levels.weak);
  e.replay.length = static_cast<std::uint16_t>(std::clamp(length_ms, 0, 0x7FFF));
  e.replay.delay = 0;
  return e;
}

std::string eventDeviceOf(const std::string& js_path, const std::string& sysfs_input) {
  char real[PATH_MAX];
  const char* base = js_path.c_str();
  if (realpath(js_path.c_str(), real) != nullptr) base = real;
  std::string name = base;
  const std::size_t slash = name.rfind('/');
  if (slash != std::string::npos) name = name.substr(slash + 1);
  if (name.rfind("js", 0) != 0) return "";
  const std::string dir = sysfs_input + "/" + name + "/device";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return "";
  std::string event;
  while (const dirent* entry = readdir(d)) {
    const std::string n = entry->d_name;
    if (n.rfind("event", 0) == 0 && n.size() > 5 &&
        n.find_first_not_of("0123456789", 5) == std::string::npos) {
      event = "/dev/input/" + n;
      break;
    }
  }
  closedir(d);
  return event;
}

bool RumbleThrottle::due(double t_s, RumbleLevels* out) {
  if (!pending_) return false;
  const bool stop = wanted_.zero();
  if (!stop && applied_once_ && t_s - last_s_ < period_s_) return false;
  *out = wanted_;
  applied_once_ = true;
  pending_ = false;
  last_s_ = t_s;
  return true;
}

bool ForceFeedback::open(const std::string& event_path, std::string* error) {
  close();
  fd_ = ::open(event_path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) {
    *error = event_path + ": " + std::strerror(errno);
    return false;
  }
  unsigned long features[(FF_MAX + 8 * sizeof(unsigned long)) / (8 * sizeof(unsigned long))] = {};
  if (ioctl(fd_, EVIOCGBIT(EV_FF, sizeof(features)), features) < 0) {
    *error = event_path + ": no force feedback (" + std::strerror(errno) + ")";
    close();
    return false;
  }
  const unsigned long bits = 8 * sizeof(unsigned long);
  if ((features[FF_RUMBLE / bits] & (1UL << (FF_RUMBLE % bits))) == 0) {
    *error = event_path + ": the device cannot rumble (no FF_RUMBLE)";
    close();
    return false;
  }
  effect_id_ = -1;
  return true;
}

bool ForceFeedback::play(const RumbleLevels& levels, int length_ms, std::string* error) {
  if (fd_ < 0) return false;
  input_event ev;
  std::memset(&ev, 0, sizeof(ev));
  ev.type = EV_FF;
  if (levels.zero()) {
    if (effect_id_ < 0) return true;
    ev.code = static_cast<std::uint16_t>(effect_id_);
    ev.value = 0;  // stop
  } else {
    ff_effect effect = rumbleEffect(levels, effect_id_, length_ms);
    if (ioctl(fd_, EVIOCSFF, &effect) < 0) {
      *error = std::string("uploading the rumble effect: ") + std::strerror(errno);
      return false;
    }
    effect_id_ = effect.id;
    ev.code = static_cast<std::uint16_t>(effect_id_);
    ev.value = 1;  // play once
  }
  if (write(fd_, &ev, sizeof(ev)) != static_cast<ssize_t>(sizeof(ev))) {
    *error = std::string("playing the rumble effect: ") + std::strerror(errno);
    return false;
  }
  return true;
}

void ForceFeedback::close() {
  if (fd_ >= 0) {
    if (effect_id_ >= 0) ioctl(fd_, EVIOCRMFF, effect_id_);
    ::close(fd_);
  }
  fd_ = -1;
  effect_id_ = -1;
}

}  // namespace wrapper
}  // namespace cbf_teleop
