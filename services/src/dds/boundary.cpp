#include "srq/services/dds/boundary.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <sstream>

namespace srq::dds {

BoundaryGuard::BoundaryGuard(std::string node) : node_(std::move(node)) {}

void BoundaryGuard::reject(const std::string& topic, const std::string& what) {
  ++rejected_;
  last_rejection_ = "rejected " + topic + ": " + what;
  spdlog::warn("{}: {} (rejected so far: {})", node_, last_rejection_, rejected_);
}

std::optional<FieldError> StampGateOptions::Validate() const {
  if (!(std::isfinite(max_lag_s) && max_lag_s > 0.0)) {
    return FieldError{"max_lag_s", "must be a finite value > 0"};
  }
  return std::nullopt;
}

StampGate::StampGate(StampGateOptions options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    throw InvalidArgument("StampGate: " + why);
  }
}

void StampGate::admit(const std::string& topic, double stamp_s) {
  const auto it = last_.find(topic);
  if (it != last_.end() && !(stamp_s > it->second)) {
    std::ostringstream os;
    os.precision(9);
    os << std::fixed << "header.stamp: " << stamp_s << " s is not after the previous " << it->second
       << " s on this topic (out of order or duplicate)";
    throw ValidationError(os.str());
  }
  if (newest_ && stamp_s < *newest_ - options_.max_lag_s) {
    std::ostringstream os;
    os.precision(3);
    os << std::fixed << "header.stamp: " << stamp_s << " s is stale, " << (*newest_ - stamp_s)
       << " s behind the newest input (max_lag_s " << options_.max_lag_s << ")";
    throw ValidationError(os.str());
  }
  last_[topic] = stamp_s;
  if (!newest_ || stamp_s > *newest_) {
    newest_ = stamp_s;
  }
}

void StampGate::reset() {
  last_.clear();
  newest_.reset();
}

std::optional<double> StampGate::last(const std::string& topic) const {
  const auto it = last_.find(topic);
  if (it == last_.end()) {
    return std::nullopt;
  }
  return it->second;
}

}  // namespace srq::dds
