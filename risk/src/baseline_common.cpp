// Shared by the two baselines: the occluded lane runs they start from; and by every method: the
// result's common fields.
#include <algorithm>

#include "zones_impl.hpp"

namespace srq::risk::detail {

std::vector<OccludedStretch> occludedStretches(RiskScene::Impl& m) {
  std::vector<OccludedStretch> out;
  for (LaneId id : m.near_lanes) {
    LaneSamples& ls = m.samples(id);
    if (ls.near_end <= ls.near_begin) {
      continue;
    }
    m.ensure(ls, ls.near_begin, ls.near_end - 1);
    std::size_t i = ls.near_begin;
    while (i < ls.near_end) {
      if (ls.state[i] != CellState::kOccluded) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j + 1 < ls.near_end && ls.state[j + 1] == CellState::kOccluded) {
        ++j;
      }
      // Runs cut by the search radius end at the last sample inside it.
      const double s0 = i == 0 ? 0.0
                        : i == ls.near_begin
                            ? ls.s(i)
                            : m.boundaryS(*ls.lane, ls.s(i), ls.s(i - 1), CellState::kOccluded);
      const double s1 = j + 1 == ls.near_end
                            ? std::min(ls.length_m(), ls.s(j))
                            : m.boundaryS(*ls.lane, ls.s(j), ls.s(j + 1), CellState::kOccluded);
      if (s1 - s0 > 0.1 * ls.step_m) {
        out.push_back({id, s0, s1});
      }
      i = j + 1;
    }
  }
  return out;
}

RiskResult newResult(const RiskScene::Impl& m, RiskMethod method) {
  RiskResult r;
  r.method = method;
  r.ego_route_s_m = m.ego_s_m;
  r.ego_reach_m = m.ego_reach_m;
  r.filter_distance_m = m.filter_distance_m;
  return r;
}

}  // namespace srq::risk::detail
