// First-in first-out queue with a capacity fixed at construction: the only allocation is in the
// constructor, so push/pop are safe on the simulation's per-tick path. Push on a full queue
// fails and leaves the queue unchanged (the caller counts the overflow).
#pragma once

#include <cstddef>
#include <vector>

#include "common/error.h"

namespace ehsteer::can {

template <typename T>
class FixedQueue {
 public:
  explicit FixedQueue(std::size_t capacity) : items_(capacity) { EHSTEER_CHECK(capacity > 0); }

  bool Push(const T& item) {
    if (size_ == items_.size()) return false;
    items_[(head_ + size_) % items_.size()] = item;
    ++size_;
    return true;
  }

  bool Pop(T& item) {
    if (size_ == 0) return false;
    item = items_[head_];
    head_ = (head_ + 1) % items_.size();
    --size_;
    return true;
  }

  /// Removes the oldest item (Front); the queue must not be empty.
  void Drop() {
    EHSTEER_CHECK(size_ > 0);
    head_ = head_ + 1 == items_.size() ? 0 : head_ + 1;
    --size_;
  }

  const T& Front() const {
    EHSTEER_CHECK(size_ > 0);
    return items_[head_];
  }

  bool Empty() const { return size_ == 0; }
  std::size_t Size() const { return size_; }
  std::size_t Capacity() const { return items_.size(); }

 private:
  std::vector<T> items_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace ehsteer::can
