#pragma once
// Private to risk/src: pieces of the phantom-zone stage the baselines reuse.

#include <optional>
#include <vector>

#include "scene_impl.hpp"
#include "srq/risk/phantom_zones.hpp"
#include "srq/risk/risk_result.hpp"

namespace srq::risk::detail {

std::optional<DynamicPvs> buildDynamicPvs(RiskScene::Impl& m, const IntersectingNode& node,
                                          std::size_t node_index);
bool keepAfterFilter(const RiskScene::Impl& m, double conflict_route_s_m,
                     const std::optional<StaticPvs>& stat);
std::optional<StaticPvs> staticPvsFrom(const std::vector<IntersectingNode>& nodes);
PedestrianZone pedestrianZone(RiskScene::Impl& m, bool set_based);

}  // namespace srq::risk::detail

namespace srq::risk::detail {

/// A maximal occluded run of one lane's samples [s0, s1] (boundaries refined by bisection).
struct OccludedStretch {
  LaneId lane_id = 0;
  double s0_m = 0.0;
  double s1_m = 0.0;
};

/// Occluded runs of every lane near the ego (the baselines' candidate sets; no node
/// classification). Runs shorter than a tenth of a sample step are dropped.
std::vector<OccludedStretch> occludedStretches(RiskScene::Impl& m);

/// An empty result of `method` with what every method reports alike from the scene (the ego's
/// route s and reach, the filter distance), so the methods' results agree on those fields.
RiskResult newResult(const RiskScene::Impl& m, RiskMethod method);

}  // namespace srq::risk::detail
