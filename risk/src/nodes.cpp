#include "srq/risk/nodes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "nodes_impl.hpp"
#include "scene_impl.hpp"

namespace srq::risk {
namespace detail {
namespace {

// Lane s between s_hidden (not VISIBLE) and s_visible (VISIBLE) where the lane becomes VISIBLE,
// bisected to a tenth of a cell.
double visibleBoundaryS(const RiskScene::Impl& m, const Lane& lane, double s_hidden,
                        double s_visible) {
  const double tol = 0.1 * m.grid->geometry.resolution_m;
  for (int it = 0; it < 30 && std::abs(s_visible - s_hidden) > tol; ++it) {
    const double mid = 0.5 * (s_hidden + s_visible);
    if (m.stateAt(lane.centerline.pointAt(mid)) == CellState::kVisible) {
      s_visible = mid;
    } else {
      s_hidden = mid;
    }
  }
  return 0.5 * (s_hidden + s_visible);
}

// Length of the not-VISIBLE stretch of the lane that adjoins the node at lane s `s_node` on its
// hidden side (`downstream` for a visible->occluded node), up to `enough_m`. Occupied samples
// count as hidden (a vehicle seen in part may hide the rest) and so do centreline points between
// two hidden samples; a stretch that reaches the lane's end continues on the next lanes and
// counts as enough_m. Both choices can only keep a node static, never drop one.
double hiddenStretch_m(RiskScene::Impl& m, LaneSamples& ls, double s_node, bool downstream,
                       double enough_m) {
  const auto n = static_cast<long>(ls.size());
  const long span = static_cast<long>(std::ceil(enough_m / ls.step_m)) + 2;
  const auto at = [&ls](long j) {
    return std::min(ls.length_m(), ls.s(static_cast<std::size_t>(j)));
  };
  if (downstream) {
    const long i = static_cast<long>(std::floor(s_node / ls.step_m)) + 1;
    if (i >= n) {
      return enough_m;
    }
    m.ensure(ls, static_cast<std::size_t>(i), static_cast<std::size_t>(std::min(n - 1, i + span)));
    for (long j = i; j < n; ++j) {
      if (ls.state[static_cast<std::size_t>(j)] == CellState::kVisible) {
        const double s_hidden = j == i ? s_node : at(j - 1);
        return std::min(enough_m, visibleBoundaryS(m, *ls.lane, s_hidden, at(j)) - s_node);
      }
      if (at(j) - s_node >= enough_m) {
        return enough_m;
      }
    }
    return enough_m;
  }
  const long i = std::min(n - 1, static_cast<long>(std::floor(s_node / ls.step_m)));
  if (i < 0) {
    return enough_m;
  }
  m.ensure(ls, static_cast<std::size_t>(std::max(0L, i - span)), static_cast<std::size_t>(i));
  for (long j = i; j >= 0; --j) {
    if (ls.state[static_cast<std::size_t>(j)] == CellState::kVisible) {
      const double s_hidden = j == i ? s_node : at(j + 1);
      return std::min(enough_m, s_node - visibleBoundaryS(m, *ls.lane, s_hidden, at(j)));
    }
    if (s_node - at(j) >= enough_m) {
      return enough_m;
    }
  }
  return enough_m;
}

}  // namespace

NodeSearch searchNodes(const RiskScene& scene) {
  RiskScene::Impl& m = scene.impl();
  const RiskOptions& opt = *m.options;
  NodeSearch out;
  for (LaneId id : m.near_lanes) {
    LaneSamples& ls = m.samples(id);
    if (ls.near_end <= ls.near_begin) {
      continue;
    }
    m.ensure(ls, ls.near_begin, ls.near_end - 1);
    for (std::size_t i = ls.near_begin + 1; i < ls.near_end; ++i) {
      const CellState a = ls.state[i - 1];
      const CellState b = ls.state[i];
      const bool o_to_v = a == CellState::kOccluded && b == CellState::kVisible;
      const bool v_to_o = a == CellState::kVisible && b == CellState::kOccluded;
      if (!o_to_v && !v_to_o) {
        continue;
      }
      // Paper IV-A-1: I = O (boundary) intersected with the centerline; refine between samples.
      const double s = m.boundaryS(*ls.lane, ls.s(i - 1), ls.s(i), a);
      IntersectingNode node;
      node.lane_id = id;
      node.lane_s_m = s;
      node.position_m = ls.lane->centerline.pointAt(s);
      node.transition =
          o_to_v ? NodeTransition::kOccludedToVisible : NodeTransition::kVisibleToOccluded;
      // Too close to (or overlapping) another vehicle: no agent fits there.
      if (m.nearOccupied(node.position_m, opt.node_clearance_m)) {
        ++out.excluded;
        continue;
      }
      const FrenetPoint f = m.projectOnRoute(node.position_m);
      node.route_s_m = f.s_m;
      node.route_d_m = f.d_m;
      out.nodes.push_back(node);
    }
  }
  // Paper eq. S/D: static if inside FRS(x_ego, T_pred), i.e. in the route corridor between the
  // ego and its reach along the route.
  // A static node's phantom is one the ego follows (assumed stopped ahead of it), so its lane must
  // run the route's way; an oncoming or crossing lane in the corridor stays dynamic.
  const double reach = m.vehicle_reach_m;
  const double cos_max = std::cos(opt.static_max_heading_deg * std::numbers::pi / 180.0);
  std::optional<std::size_t> first_static;
  for (std::size_t k = 0; k < out.nodes.size(); ++k) {
    IntersectingNode& n = out.nodes[k];
    const FrenetPoint f{n.route_s_m, n.route_d_m};
    n.is_static =
        m.inCorridor(f) && n.route_s_m >= m.ego_s_m && n.route_s_m <= m.ego_s_m + m.ego_reach_m;
    if (n.is_static) {
      const Lane& lane = m.map->at(n.lane_id);
      const Vector2d lane_dir = lane.centerline.tangentAt(n.lane_s_m);
      const Vector2d route_dir = m.route->path().tangentAt(n.route_s_m);
      n.is_static = lane_dir.dot(route_dir) >= cos_max - 1e-12;
    }
    // The static PVS is a vehicle stopped at the node (paper IV-B-1, IV-C): its lane must have
    // room for one on the node's hidden side. Otherwise the node stays dynamic: an
    // occluded->visible one still gets its (short) dynamic PVS, and the next static node along
    // the route becomes the first one.
    if (n.is_static && opt.static_min_hidden_length_m > 0.0) {
      const bool downstream = n.transition == NodeTransition::kVisibleToOccluded;
      const double len = hiddenStretch_m(m, m.samples(n.lane_id), n.lane_s_m, downstream,
                                         opt.static_min_hidden_length_m);
      n.is_static = len >= opt.static_min_hidden_length_m - 1e-9;
    }
    // Paper eq. RN/IN: FRS(node, T_pred) meets the route (ahead of the ego).
    const auto hit = m.firstConflict(n.lane_id, n.lane_s_m, reach);
    n.is_relevant = hit.has_value();
    if (hit) {
      n.conflict_route_s_m = hit->route_s_m;
      n.conflict_distance_m = hit->distance_m;
    }
    if (n.is_static && n.is_relevant &&
        (!first_static || n.route_s_m < out.nodes[*first_static].route_s_m)) {
      first_static = k;
    }
  }
  // Only the first static node reached along the route stays relevant (paper IV-A-3).
  for (std::size_t k = 0; k < out.nodes.size(); ++k) {
    IntersectingNode& n = out.nodes[k];
    if (n.is_static && k != first_static) {
      n.is_relevant = false;
    }
  }
  out.first_static = first_static;
  return out;
}

void addNodes(const RiskScene& scene, RiskResult& r) {
  NodeSearch ns = searchNodes(scene);
  r.nodes = std::move(ns.nodes);
  r.excluded_node_count = ns.excluded;
}

}  // namespace detail

std::vector<IntersectingNode> findNodes(const RiskScene& scene) {
  return detail::searchNodes(scene).nodes;
}

std::vector<IntersectingNode> findNodes(const RiskScene& scene, std::size_t* excluded_count) {
  detail::NodeSearch ns = detail::searchNodes(scene);
  if (excluded_count != nullptr) {
    *excluded_count = ns.excluded;
  }
  return std::move(ns.nodes);
}

}  // namespace srq::risk
