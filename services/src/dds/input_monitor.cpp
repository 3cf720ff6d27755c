#include "srq/services/dds/input_monitor.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "srq/base/clock.hpp"
#include "srq/base/errors.hpp"

namespace srq::dds {

std::optional<FieldError> InputMonitorOptions::Validate() const {
  if (!(std::isfinite(gap_factor) && gap_factor > 1.0)) {
    return FieldError{"gap_factor", "must be a finite value > 1"};
  }
  if (!(std::isfinite(stall_s) && stall_s > 0.0)) {
    return FieldError{"stall_s", "must be a finite value > 0"};
  }
  if (period_window == 0) {
    return FieldError{"period_window", "must be >= 1"};
  }
  return std::nullopt;
}

InputMonitor::InputMonitor(std::string topic, InputMonitorOptions options)
    : topic_(std::move(topic)), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    throw InvalidArgument("InputMonitor: " + why);
  }
}

std::optional<double> InputMonitor::periodS() const {
  if (intervals_.empty()) {
    return std::nullopt;
  }
  return *std::min_element(intervals_.begin(), intervals_.end());
}

bool InputMonitor::accepted(double stamp_s, Clock::time_point now) {
  bool gap = false;
  if (last_stamp_) {
    const double interval = stamp_s - *last_stamp_;
    const std::optional<double> period = periodS();
    if (period && interval > options_.gap_factor * *period) {
      gap = true;
      ++gaps_;
      std::ostringstream os;
      os.precision(3);
      os << std::fixed << "gap on " << topic_ << ": " << interval << " s between stamps "
         << *last_stamp_ << " and " << stamp_s << " (period " << *period << " s, about "
         << std::lround(interval / *period) - 1 << " frame(s) lost)";
      last_fault_ = os.str();
    }
    intervals_.push_back(interval);
    if (intervals_.size() > options_.period_window) {
      intervals_.pop_front();
    }
  }
  last_stamp_ = stamp_s;
  last_arrival_ = now;
  stale_ = false;
  return gap;
}

bool InputMonitor::checkStall(Clock::time_point now) {
  if (stale_ || !last_arrival_) {
    return false;
  }
  const double age = ageS(now);
  if (age <= options_.stall_s) {
    return false;
  }
  stale_ = true;
  ++stalls_;
  std::ostringstream os;
  os.precision(3);
  os << std::fixed << "stall: no " << topic_ << " for more than " << options_.stall_s
     << " s since stamp " << *last_stamp_ << "; the last output is stale";
  last_fault_ = os.str();
  return true;
}

double InputMonitor::ageS(Clock::time_point now) const {
  if (!last_arrival_) {
    return -1.0;
  }
  return std::chrono::duration<double>(now - *last_arrival_).count();
}

void noteInput(const char* node, InputMonitor& monitor, double stamp_s) {
  const auto now = InputMonitor::Clock::now();
  const bool was_stale = monitor.stale();
  const double age_s = monitor.ageS(now);
  if (monitor.accepted(stamp_s, now)) {
    spdlog::warn("{}: {}", node, monitor.lastFault());
  }
  if (was_stale) {
    spdlog::info("{}: input again after {:.1f} s (stamp {:.6f})", node, age_s, stamp_s);
  }
}

bool checkStall(const char* node, InputMonitor& monitor) {
  if (!monitor.checkStall(InputMonitor::Clock::now())) {
    return false;
  }
  spdlog::warn("{}: {}", node, monitor.lastFault());
  return true;
}

ServiceStatusMessage serviceStatus(const char* node, const BoundaryGuard& guard,
                                   const InputMonitor& monitor) {
  ServiceStatusMessage status;
  status.header = {wallNow(), ""};
  status.node = node;
  status.received = guard.received();
  status.rejected = guard.rejected();
  status.published = guard.published();
  status.failed = guard.failed();
  status.last_rejection = guard.lastRejection();
  status.input_gaps = monitor.gaps();
  status.stalls = monitor.stalls();
  status.stale = monitor.stale();
  status.input_age_s = monitor.ageS(InputMonitor::Clock::now());
  status.last_fault = monitor.lastFault();
  return status;
}

}  // namespace srq::dds
