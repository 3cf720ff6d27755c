#include "srq/risk/particles.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "srq/risk/risk_map.hpp"
#include "zones_impl.hpp"

namespace srq::risk {
namespace {

// The lane path a particle follows: its stretch's lane, then one successor per lane end.
struct PathLane {
  LaneId id;
  double pvs_s0;  // PVS s at lane s = 0
  double len;
};

}  // namespace

RiskResult assessParticles(const RiskScene& scene) {
  RiskScene::Impl& m = scene.impl();
  const RiskOptions& opt = *m.options;
  RiskResult r = detail::newResult(m, RiskMethod::kParticles);
  const double reach = m.vehicle_reach_m;
  const double v_max = opt.vehicle_v_max_mps;
  const double bin = opt.node_step_m;

  // Yu et al. 2019: particles over every occluded lane cell, no node classification.
  const std::vector<detail::OccludedStretch> stretches = detail::occludedStretches(m);
  double total_len = 0.0;
  for (const auto& st : stretches) {
    total_len += st.s1_m - st.s0_m;
  }
  if (stretches.empty() || total_len <= 0.0) {
    r.route_profile = computeRouteProfile(r, *m.map, *m.route, opt);
    return r;
  }
  std::mt19937_64 rng(opt.particle_seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<PathLane> path;
  std::vector<std::uint32_t> counts;
  for (const detail::OccludedStretch& st : stretches) {
    const double len = st.s1_m - st.s0_m;
    const int n = std::max(1, static_cast<int>(std::lround(opt.particle_count * len / total_len)));
    const auto n_bins = static_cast<std::size_t>(std::ceil((len + reach) / bin)) + 1;
    counts.assign(n_bins, 0);
    const Lane& lane0 = m.map->at(st.lane_id);
    for (int p = 0; p < n; ++p) {
      const double x = st.s0_m + len * unit(rng);
      const double v = v_max * unit(rng);
      // Propagate along the lane graph for T_pred at constant speed, choosing a random successor
      // at each lane end; the particle passes every position in [x, x + v T] of its path.
      double end = x + v * m.t_pred_s;
      double lane_end = lane0.centerline.length_m();
      const Lane* lane = &lane0;
      double pvs_at_lane0 = 0.0;
      int depth = 0;
      while (end > pvs_at_lane0 + lane_end && depth < 32) {
        if (lane->successors.empty()) {
          end = pvs_at_lane0 + lane_end;  // the map ends: the particle stops there
          break;
        }
        const std::size_t k = std::min<std::size_t>(
            lane->successors.size() - 1,
            static_cast<std::size_t>(unit(rng) * static_cast<double>(lane->successors.size())));
        pvs_at_lane0 += lane_end;
        lane = &m.map->at(lane->successors[k]);
        lane_end = lane->centerline.length_m();
        ++depth;
      }
      // Bins whose centre the particle passes.
      const double b0 = std::ceil((x - st.s0_m) / bin - 0.5);
      const double b1 = std::floor((end - st.s0_m) / bin - 0.5);
      for (auto b = static_cast<long>(std::max(0.0, b0));
           b <= static_cast<long>(b1) && b < static_cast<long>(n_bins); ++b) {
        ++counts[static_cast<std::size_t>(b)];
      }
    }
    // Relevant only if its reachable stretch meets the route corridor ahead of the ego (the
    // particles that can collide with the route path).
    const auto hit = m.firstConflict(st.lane_id, st.s0_m, len + reach);
    if (!hit) {
      continue;
    }
    DynamicPvs set;
    set.model = PvsModel::kParticles;
    set.lane_id = st.lane_id;
    set.s_start_m = st.s0_m;
    set.s_end_m = st.s1_m;
    set.v_max_mps = v_max;
    set.t_pred_s = m.t_pred_s;
    set.conflict_route_s_m = hit->route_s_m;
    set.conflict_pvs_s_m = st.s0_m + hit->distance_m;
    set.conflict_position_m = hit->position_m;
    set.particle_count = n;
    set.particle_bin_m = bin;
    // g_hat(s) = (L v_max) * share of the set's particles passing s: the Monte Carlo estimate of
    // the measure of (x, v) reaching s (the quantity SRQ's g gives in closed form).
    set.particle_g.resize(n_bins);
    const double scale = len * v_max / n;
    for (std::size_t b = 0; b < n_bins; ++b) {
      set.particle_g[b] = static_cast<float>(scale * counts[b]);
    }
    set.occluded_pieces.push_back({st.lane_id, st.s0_m, st.s1_m, st.s0_m});
    m.reachPieces(st.lane_id, st.s1_m, st.s1_m, reach, set.reach_pieces);
    r.dynamic_pvs.push_back(std::move(set));
  }
  // Yu et al. model vehicles only (paper V-A: baseline 2 cannot handle occluded pedestrians).
  r.route_profile = computeRouteProfile(r, *m.map, *m.route, opt);
  return r;
}

}  // namespace srq::risk
