#include "srq/risk/risk_assessment.hpp"

#include "nodes_impl.hpp"
#include "srq/risk/particles.hpp"
#include "srq/risk/set_based.hpp"
#include "zones_impl.hpp"

namespace srq::risk {

RiskResult assessRisk(const RiskScene& scene, RiskMethod method) {
  if (method == RiskMethod::kParticles) {
    return assessParticles(scene);
  }
  if (method == RiskMethod::kSetBased) {
    return assessSetBased(scene);
  }
  RiskScene::Impl& m = scene.impl();
  RiskResult r = detail::newResult(m, RiskMethod::kSrq);
  detail::addNodes(scene, r);                          // paper IV-A
  PhantomZones z = inferPhantomZones(scene, r.nodes);  // paper IV-B
  r.dynamic_pvs = std::move(z.dynamic_pvs);
  r.filtered_pvs_count = z.filtered_pvs_count;
  r.static_pvs = z.static_pvs;
  r.ppz = std::move(z.ppz);
  r.route_profile = computeRouteProfile(r, *m.map, *m.route, *m.options);  // paper IV-C, IV-D
  return r;
}

RiskResult assessRisk(const LaneMap& map, const Route& route, const VisibilityGrid& grid,
                      const EgoState& ego, const RiskOptions& options, RiskMethod method,
                      const VisibilityGrid* pedestrian_grid) {
  const RiskScene scene(map, route, grid, ego, options, pedestrian_grid);
  return assessRisk(scene, method);
}

}  // namespace srq::risk
