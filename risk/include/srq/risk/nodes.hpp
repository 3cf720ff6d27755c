#pragma once
// Intersecting nodes and their classification (paper IV-A): where lane centerlines cross the
// boundary of the observable region, static/dynamic by the ego's FRS, relevant/irrelevant by the
// phantom vehicle's FRS meeting the route.

#include <optional>
#include <vector>

#include "srq/risk/risk_scene.hpp"

namespace srq::risk {

/// Direction of the visibility change along the lane's direction of travel.
enum class NodeTransition {
  kOccludedToVisible,  ///< occluded upstream, visible downstream: downstream end of a hidden
                       ///< stretch
  kVisibleToOccluded,  ///< visible upstream, occluded downstream
};

/// One intersecting node: a point of a lane centerline on the visible/occluded boundary.
struct IntersectingNode {
  Position2d position_m{0.0, 0.0};  ///< [m] map frame, on the lane centerline
  LaneId lane_id = 0;
  double lane_s_m = 0.0;  ///< [m] arc length along the lane's centerline
  NodeTransition transition = NodeTransition::kOccludedToVisible;
  double route_s_m = 0.0;  ///< [m] Frenet projection onto the route path
  double route_d_m = 0.0;  ///< [m] lateral offset from the route path (> 0 left)
  bool is_static = false;  ///< inside FRS(x_ego, T_pred) (paper eq. S/D)
  /// FRS(node, T_pred) meets the route ahead of the ego (paper eq. RN/IN); among static nodes only
  /// the first one along the route keeps this flag.
  bool is_relevant = false;
  /// [m] route s where a phantom leaving this node first enters the route corridor (relevant
  /// nodes; static nodes: their own route s).
  std::optional<double> conflict_route_s_m;
  /// [m] lane-graph distance from the node to that entry point.
  std::optional<double> conflict_distance_m;
};

/// Paper IV-A: samples every lane near the ego at options.node_step_m, puts a node where
/// consecutive samples change between VISIBLE and OCCLUDED (position refined by bisection to a
/// tenth of a cell), drops nodes within options.node_clearance_m of an occupied cell, and
/// classifies the rest. Sorted by lane id, then lane s.
std::vector<IntersectingNode> findNodes(const RiskScene& scene);
/// The same, also counting the nodes dropped by the clearance rule into *excluded_count.
std::vector<IntersectingNode> findNodes(const RiskScene& scene, std::size_t* excluded_count);

}  // namespace srq::risk
