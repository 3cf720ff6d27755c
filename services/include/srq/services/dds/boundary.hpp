#pragma once
// The service boundary policy: a message that fails validation is
// rejected with ONE log line naming the topic and field, counted, and the service goes on.
// StampGate adds the checks that need history: out-of-order and stale stamps.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "srq/base/errors.hpp"

namespace srq::dds {

/// Counters and the last rejection line of one service.
class BoundaryGuard {
 public:
  /// @param node service name used in log lines
  explicit BoundaryGuard(std::string node);

  /// Runs f(); an srq::InputError (ValidationError, ParseError, ...) from it is logged as
  /// "<node>: rejected <topic>: <message>" (spdlog warn), counted, and false is returned.
  /// Other exceptions propagate.
  template <typename F>
  bool accept(const std::string& topic, F&& f) {
    ++received_;
    try {
      f();
      return true;
    } catch (const InputError& e) {
      reject(topic, e.what());
      return false;
    }
  }

  /// Counts and logs a rejection found by the caller.
  void reject(const std::string& topic, const std::string& what);
  /// Counts a frame whose processing threw (logged by the caller).
  void countFailure() { ++failed_; }
  void countPublished() { ++published_; }

  std::uint64_t received() const { return received_; }
  std::uint64_t rejected() const { return rejected_; }
  std::uint64_t published() const { return published_; }
  std::uint64_t failed() const { return failed_; }
  const std::string& lastRejection() const { return last_rejection_; }
  const std::string& node() const { return node_; }

 private:
  std::string node_;
  std::uint64_t received_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t published_ = 0;
  std::uint64_t failed_ = 0;
  std::string last_rejection_;
};

struct StampGateOptions {
  /// [s] a message whose stamp is older than the newest stamp accepted on ANY input by more
  /// than this is stale (e.g. an ego state from seconds before the cloud). 1 s = 10 frames of a
  /// 10 Hz lidar (tuning). Independent of the wall clock, so recorded stamps replay fine.
  double max_lag_s = 1.0;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
  /// Ceres-style: false and *why = "field message" if Validate() finds an error.
  bool IsValid(std::string* why) const { return reportValidity(Validate(), why); }
};

/// Per-topic stamp monotonicity and cross-topic staleness.
class StampGate {
 public:
  /// @throws InvalidArgument if !options.IsValid().
  explicit StampGate(StampGateOptions options = {});

  /// Accepts stamp_s on `topic` and remembers it.
  /// @throws ValidationError "header.stamp: ..." when stamp_s is not after the last accepted
  /// stamp of that topic (out of order or duplicate) or lags the newest accepted stamp of any
  /// topic by more than max_lag_s (stale). A rejected stamp changes nothing.
  void admit(const std::string& topic, double stamp_s);

  /// Forgets the history (e.g. a replay restarted from the beginning).
  void reset();
  std::optional<double> last(const std::string& topic) const;

 private:
  StampGateOptions options_;
  std::map<std::string, double> last_;
  std::optional<double> newest_;
};

}  // namespace srq::dds
