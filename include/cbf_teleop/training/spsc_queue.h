// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <atomic>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace cbf_teleop {
namespace training {

/// A bounded single-producer single-consumer queue: one thread pushes, one other thread pops.
/// Both are lock-free and wait-free and never allocate (the storage is allocated at
/// construction); push() fails when the queue is full instead of waiting.
template <typename T>
class SpscQueue {
  static_assert(std::is_trivially_copyable<T>::value, "SpscQueue holds trivially copyable values");

 public:
  /// Room for `capacity` values (≥ 1).
  explicit SpscQueue(std::size_t capacity) : slots_(capacity + 1) {}

  /// Producer only. False when full (the value is not queued).
  bool push(const T& value) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t next = advance(tail);
    if (next == head_.load(std::memory_order_acquire)) return false;
    slots_[tail] = value;
    tail_.store(next, std::memory_order_release);
    return true;
  }

  /// Consumer only. False when empty.
  bool pop(T* value) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return false;
    *value = slots_[head];
    head_.store(advance(head), std::memory_order_release);
    return true;
  }

  std::size_t capacity() const { return slots_.size() - 1; }

 private:
  std::size_t advance(std::size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }

  std::vector<T> slots_;
  std::atomic<std::size_t> head_{0};  ///< Next to pop (consumer's).
  std::atomic<std::size_t> tail_{0};  ///< Next free slot (producer's).
};

}  // namespace training
}  // namespace cbf_teleop
