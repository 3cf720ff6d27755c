#pragma once
// A waitset over readers' read conditions and one guard condition, so a service loop can block
// until any input has data, or until another thread (or the signal watcher) calls wake().

#include <chrono>

#include "srq/services/dds/participant.hpp"
#include "srq/services/dds/reader.hpp"

namespace srq::dds {

class WaitSet {
 public:
  /// @throws IoError.
  explicit WaitSet(const Participant& participant);

  template <typename T>
  void attach(const Reader<T>& reader) {
    attachCondition(reader.conditionHandle(), "attach reader '" + reader.topicName() + "'");
  }

  /// Blocks until a reader has data, wake() was called, or timeout passes.
  /// @returns the number of triggered conditions (0 on timeout). Clears a pending wake().
  /// @throws IoError.
  int wait(std::chrono::milliseconds timeout);
  /// Makes the current or next wait() return. Thread-safe (not async-signal-safe: signal
  /// handlers set a flag that the loop checks after each bounded wait instead).
  void wake();

 private:
  void attachCondition(dds_entity_t condition, const std::string& what);
  Entity waitset_;
  Entity guard_;
};

}  // namespace srq::dds
