#pragma once
// What a service tells about the timing of its main input (rt/points for perception,
// rt/speed_limits for the planner) on rt/srq/status: gaps in the stamps (lost frames) and stalls
// (no input for a while, wall clock). A service never republishes an old output when its input
// stalls; the status says the last output is stale instead.

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "srq/base/errors.hpp"
#include "srq/services/dds/boundary.hpp"
#include "srq/services/dds/messages.hpp"

namespace srq::dds {

struct InputMonitorOptions {
  /// [-] an accepted stamp more than this many nominal periods after the previous one is a gap
  /// (frames lost on the way). 1.5: one lost frame doubles the interval; jitter stays below.
  double gap_factor = 1.5;
  /// [s] wall time without an accepted input after which the service's last output is stale (a
  /// stall). The services use DdsServiceOptions::max_lag_s: an input older than that is stale.
  double stall_s = 1.0;
  /// [intervals] the nominal period is the smallest of the last this many stamp intervals (gaps
  /// only lengthen intervals, so the minimum is the sensor's period).
  std::size_t period_window = 10;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
  /// Ceres-style: false and *why = "field message" if Validate() finds an error.
  bool IsValid(std::string* why) const { return reportValidity(Validate(), why); }
};

class InputMonitor {
 public:
  using Clock = std::chrono::steady_clock;

  /// @param topic the input's name in log lines and last_fault
  /// @throws InvalidArgument if !options.IsValid().
  InputMonitor(std::string topic, InputMonitorOptions options = {});

  /// An input accepted at `now` with stamp stamp_s (stamps are strictly increasing: the
  /// StampGate rejected the others). Ends a stall. Returns true if it opened a gap (counted,
  /// last_fault set).
  bool accepted(double stamp_s, Clock::time_point now);

  /// Checks for a stall at `now`: returns true once per stall, when no input was accepted for
  /// more than stall_s since the last one (counted, last_fault set, stale() from then on).
  /// Before the first input there is nothing to go stale.
  bool checkStall(Clock::time_point now);

  /// Records a fault found by the service itself (e.g. a degenerate scan) as last_fault.
  void note(std::string fault) { last_fault_ = std::move(fault); }

  bool stale() const { return stale_; }
  /// [s] wall time since the last accepted input at `now`; -1 before the first.
  double ageS(Clock::time_point now) const;
  std::uint64_t gaps() const { return gaps_; }
  std::uint64_t stalls() const { return stalls_; }
  /// The line of the last gap, stall or noted fault ("" if none).
  const std::string& lastFault() const { return last_fault_; }
  /// [s] the nominal period (none until two inputs).
  std::optional<double> periodS() const;

 private:
  std::string topic_;
  InputMonitorOptions options_;
  std::optional<double> last_stamp_;
  std::optional<Clock::time_point> last_arrival_;
  std::deque<double> intervals_;
  bool stale_ = false;
  std::uint64_t gaps_ = 0;
  std::uint64_t stalls_ = 0;
  std::string last_fault_;
};

/// The services' use of a monitor: accepted() now, a gap logged as "<node>: <fault>" (warn), the
/// end of a stall as info.
void noteInput(const char* node, InputMonitor& monitor, double stamp_s);
/// checkStall() now; a new stall is logged (warn). @returns true when one began.
bool checkStall(const char* node, InputMonitor& monitor);
/// The status a service publishes, stamped now (wall clock): its boundary counters (received,
/// rejected, published, failed, the last rejection) and its input monitor's gaps, stalls,
/// staleness, input age and last fault. The service adds what only it knows.
ServiceStatusMessage serviceStatus(const char* node, const BoundaryGuard& guard,
                                   const InputMonitor& monitor);

}  // namespace srq::dds
