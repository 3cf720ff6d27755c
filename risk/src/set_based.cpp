#include "srq/risk/set_based.hpp"

#include <algorithm>

#include "nodes_impl.hpp"
#include "srq/risk/risk_map.hpp"
#include "zones_impl.hpp"

namespace srq::risk {

RiskResult assessSetBased(const RiskScene& scene) {
  RiskScene::Impl& m = scene.impl();
  RiskResult r = detail::newResult(m, RiskMethod::kSetBased);
  // Koschi & Althoff's static edges: the first relevant static node is the stop point.
  detail::addNodes(scene, r);
  r.static_pvs = detail::staticPvsFrom(r.nodes);
  const double reach = m.vehicle_reach_m;
  for (const detail::OccludedStretch& st : detail::occludedStretches(m)) {
    // The union of the reachable sets of the stretch's points is [s0, s1 + v_max T] over every
    // successor branch; it is relevant if it meets the route corridor ahead of the ego.
    const auto hit = m.firstConflict(st.lane_id, st.s0_m, (st.s1_m - st.s0_m) + reach);
    if (!hit) {
      continue;
    }
    DynamicPvs set;
    set.model = PvsModel::kSetBased;
    set.lane_id = st.lane_id;
    const double conflict_pvs_s = st.s0_m + hit->distance_m;
    // Points farther upstream than v_max T from the conflict cannot reach the route in time.
    set.s_start_m = std::max(st.s0_m, conflict_pvs_s - reach);
    set.s_end_m = st.s1_m;
    set.v_max_mps = m.options->vehicle_v_max_mps;
    set.t_pred_s = m.t_pred_s;
    set.conflict_route_s_m = hit->route_s_m;
    set.conflict_pvs_s_m = conflict_pvs_s;
    set.conflict_position_m = hit->position_m;
    if (set.s_end_m > set.s_start_m) {
      set.occluded_pieces.push_back({st.lane_id, set.s_start_m, set.s_end_m, set.s_start_m});
    }
    m.reachPieces(st.lane_id, set.s_end_m, set.s_end_m, reach, set.reach_pieces);
    r.dynamic_pvs.push_back(std::move(set));
  }
  r.ppz = detail::pedestrianZone(m, true);
  r.route_profile = computeRouteProfile(r, *m.map, *m.route, *m.options);
  // No quantification: the profile is an indicator.
  for (std::size_t k = 0; k < r.route_profile.size(); ++k) {
    r.route_profile.vehicle_risk[k] = std::min(1.0, r.route_profile.vehicle_risk[k]);
    r.route_profile.pedestrian_risk[k] = std::min(1.0, r.route_profile.pedestrian_risk[k]);
    r.route_profile.risk[k] =
        std::max(r.route_profile.vehicle_risk[k], r.route_profile.pedestrian_risk[k]);
  }
  return r;
}

}  // namespace srq::risk
