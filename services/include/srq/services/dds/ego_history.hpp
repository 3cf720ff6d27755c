#pragma once
// The recent rt/ego_state samples a service matches its inputs against by stamp (the perception
// service for clouds, the planner service for speed limits).

#include <cmath>
#include <cstddef>
#include <deque>

#include "srq/services/dds/convert.hpp"

namespace srq::dds {

class EgoHistory {
 public:
  /// 2000 states = 200 s of a 10 Hz ego-state stream: far more than any input waits for.
  static constexpr std::size_t kDefaultCapacity = 2000;

  explicit EgoHistory(std::size_t capacity = kDefaultCapacity) : capacity_(capacity) {}

  /// Appends a state in arrival order; the oldest one goes beyond the capacity.
  void push(const StampedEgoState& state) {
    states_.push_back(state);
    if (states_.size() > capacity_) {
      states_.pop_front();
    }
  }

  /// The state whose stamp is nearest stamp_s (the oldest of equally near ones); nullptr if none.
  const StampedEgoState* nearest(double stamp_s) const {
    const StampedEgoState* best = nullptr;
    for (const StampedEgoState& e : states_) {
      if (best == nullptr || std::abs(e.stamp_s - stamp_s) < std::abs(best->stamp_s - stamp_s)) {
        best = &e;
      }
    }
    return best;
  }

  /// The nearest state if it lies within match_s of stamp_s; nullptr otherwise.
  const StampedEgoState* matching(double stamp_s, double match_s) const {
    const StampedEgoState* best = nearest(stamp_s);
    return best != nullptr && std::abs(best->stamp_s - stamp_s) <= match_s ? best : nullptr;
  }

  /// True once a state newer than stamp_s + match_s has come: ego states arrive in stamp order, so
  /// no state matching stamp_s will follow.
  bool passed(double stamp_s, double match_s) const {
    return !states_.empty() && states_.back().stamp_s > stamp_s + match_s;
  }

  /// The last state received; nullptr if none.
  const StampedEgoState* newest() const { return states_.empty() ? nullptr : &states_.back(); }

 private:
  std::size_t capacity_;
  std::deque<StampedEgoState> states_;
};

}  // namespace srq::dds
