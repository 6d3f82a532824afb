// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/input_source.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

// Publishers remembered at most: a long-lived node may see many come and go; the absent ones are
// forgotten first (never the bound one).
constexpr std::size_t kMaxPublishers = 16;

}  // namespace

InputSource::InputSource(double window_s) : window_s_(window_s) {}

InputSource::Verdict InputSource::accept(const std::string& publisher, double t_s) {
  int index = -1;
  for (std::size_t i = 0; i < publishers_.size(); ++i) {
    if (publishers_[i].name == publisher) index = static_cast<int>(i);
  }
  if (index < 0) {
    if (publishers_.size() >= kMaxPublishers) {
      for (std::size_t i = 0; i < publishers_.size(); ++i) {
        if (static_cast<int>(i) != bound_ && !isPresent(publishers_[i], t_s)) {
          const int erased = static_cast<int>(i);
          publishers_.erase(publishers_.begin() + erased);
          if (bound_ > erased) --bound_;
          if (latest_ == erased) {
            latest_ = -1;
          } else if (latest_ > erased) {
            --latest_;
          }
          break;
        }
      }
    }
    publishers_.push_back(Publisher{publisher, t_s, false});
    index = static_cast<int>(publishers_.size()) - 1;
  }
  Publisher& p = publishers_[index];
  if (!isPresent(p, t_s)) p.reported = false;  // back after an absence: a newcomer again
  p.last_s = t_s;
  if (bound_ < 0 || index == bound_) {
    latest_ = index;
    return Verdict::kUse;
  }
  ++ignored_;
  if (p.reported) return Verdict::kIgnore;
  p.reported = true;
  return Verdict::kIgnoreNewcomer;
}

int InputSource::count(double t_s) const {
  int n = 0;
  for (const Publisher& p : publishers_) n += isPresent(p, t_s) ? 1 : 0;
  return n;
}

std::vector<std::string> InputSource::present(double t_s) const {
  std::vector<std::string> names;
  for (const Publisher& p : publishers_) {
    if (isPresent(p, t_s)) names.push_back(p.name);
  }
  return names;
}

std::vector<std::string> InputSource::intruders(double t_s) const {
  std::vector<std::string> names;
  if (bound_ < 0) return names;
  for (std::size_t i = 0; i < publishers_.size(); ++i) {
    if (static_cast<int>(i) != bound_ && isPresent(publishers_[i], t_s)) {
      names.push_back(publishers_[i].name);
    }
  }
  return names;
}

void InputSource::bind() {
  bound_ = latest_;
  for (Publisher& p : publishers_) p.reported = false;
}

void InputSource::unbind() { bound_ = -1; }

std::string InputSource::boundTo() const { return bound_ < 0 ? "" : publishers_[bound_].name; }

std::string joinNames(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) text += i + 1 == names.size() ? " and " : ", ";
    text += names[i];
  }
  return text;
}

}  // namespace wrapper
}  // namespace cbf_teleop
