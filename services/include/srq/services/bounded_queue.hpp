#pragma once
// The one hand-over between two threads of srq: a bounded FIFO with one producer and one
// consumer (`srq process --workers 2`: mapping -> risk and rendering; the perception service:
// assessment -> map publishing). Bounded, so a slow consumer makes the producer wait instead of
// growing memory; nothing is dropped.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

namespace srq::services {

template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}

  /// Blocks while full. @returns false (the item is not queued) once the consumer has closed
  /// the queue.
  bool push(T item) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return items_.size() < capacity_ || closed_; });
    if (closed_) {
      return false;
    }
    items_.push_back(std::move(item));
    changed_.notify_all();
    return true;
  }

  /// Blocks while empty. @returns nullopt once the producer is done and the queue is drained.
  /// The item counts as in flight until the consumer calls taskDone().
  std::optional<T> pop() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return !items_.empty() || done_; });
    if (items_.empty()) {
      return std::nullopt;
    }
    std::optional<T> item(std::move(items_.front()));
    items_.pop_front();
    ++in_flight_;
    changed_.notify_all();
    return item;
  }

  /// The consumer has finished the item it popped last.
  void taskDone() {
    std::lock_guard lock(mutex_);
    if (in_flight_ > 0) {
      --in_flight_;
    }
    changed_.notify_all();
  }

  /// Blocks until nothing is queued and no popped item is in flight (taskDone() for each).
  void waitIdle() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return items_.empty() && in_flight_ == 0; });
  }

  /// The producer pushes no more: pop() drains what is queued, then returns nullopt.
  void producerDone() {
    std::lock_guard lock(mutex_);
    done_ = true;
    changed_.notify_all();
  }

  /// The consumer takes no more: a waiting or later push() returns false.
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    changed_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::deque<T> items_;
  std::size_t in_flight_ = 0;
  bool done_ = false;
  bool closed_ = false;
  std::mutex mutex_;
  std::condition_variable changed_;
};

}  // namespace srq::services
