#pragma once
// Phantom agent zone (paper IV-B): the static PVS (a stop point), the dynamic PVS [s_s, s_e] on
// lanes whose phantoms can reach the route, and the phantom pedestrian zone.

#include <optional>
#include <vector>

#include "srq/risk/nodes.hpp"

namespace srq::risk {

/// A stretch of one lane mapped into a PVS's own longitudinal frame: pvs s = pvs_s0_m + (lane s -
/// lane_s0_m). A PVS that continues into predecessors or successors is a chain of pieces.
struct LanePiece {
  LaneId lane_id = 0;
  double lane_s0_m = 0.0;  ///< [m] start on the lane's centerline
  double lane_s1_m = 0.0;  ///< [m] end on the lane's centerline (> lane_s0_m)
  double pvs_s0_m = 0.0;   ///< [m] PVS s at lane_s0_m
  double pvsS(double lane_s_m) const { return pvs_s0_m + (lane_s_m - lane_s0_m); }
};

/// How a phantom vehicle set turns into risk along its lanes.
enum class PvsModel {
  kSrq,        ///< o(s) = (s_e - s_s) g(s) in closed form, times w(d) (paper IV-C, IV-D)
  kParticles,  ///< (s_e - s_s) * Monte Carlo estimate of g(s) from particles, times w(d)
  kSetBased,   ///< 1 over the lane area of its reachable set (no quantification)
};

/// A dynamic phantom vehicle set (paper IV-B-2): the occluded stretch [s_s, s_e] upstream of a
/// relevant dynamic node, in the Frenet frame of the node's lane (s_s < 0 when the stretch
/// reaches into a predecessor). The phantom drives downstream at up to v_max for T_pred.
struct DynamicPvs {
  LaneId lane_id = 0;               ///< lane of the node (the frame of s_start_m/s_end_m)
  double s_start_m = 0.0;           ///< [m] s_s, upstream end
  double s_end_m = 0.0;             ///< [m] s_e, downstream end (the node)
  double v_max_mps = 0.0;           ///< [m/s] phantom speed bound used for g(s)
  double t_pred_s = 0.0;            ///< [s] horizon used for g(s)
  double conflict_route_s_m = 0.0;  ///< [m] route s where its reachable stretch first enters the
                                    ///< route corridor
  double conflict_pvs_s_m = 0.0;    ///< [m] the same point in the PVS frame
  Position2d conflict_position_m{0.0, 0.0};  ///< [m] map frame
  std::optional<std::size_t> node_index;     ///< index into RiskResult::nodes (SRQ)
  /// The occluded stretch [s_s, s_e] as lane pieces, upstream first.
  std::vector<LanePiece> occluded_pieces;
  /// Where the phantom can be within T_pred beyond s_e: (s_e, s_e + v_max T] over every successor
  /// branch (pieces of different branches may share PVS s).
  std::vector<LanePiece> reach_pieces;

  PvsModel model = PvsModel::kSrq;
  /// kParticles: Monte Carlo estimate of g on bins of particle_bin_m starting at s_start_m.
  std::vector<float> particle_g;
  double particle_bin_m = 0.5;  ///< [m]
  int particle_count = 0;       ///< particles sampled in this set

  double length_m() const { return s_end_m - s_start_m; }
  /// Longitudinal risk at PVS s: o(s) for kSrq, (s_e - s_s) * estimated g for kParticles,
  /// 1 inside [s_s, s_e + v_max T] for kSetBased.
  double longitudinalRisk(double pvs_s_m) const;
};

/// The static PVS (paper IV-B-1): the first relevant static node; its phantom is assumed stopped,
/// so the ego must be able to stop before it.
struct StaticPvs {
  Position2d position_m{0.0, 0.0};  ///< [m] map frame
  LaneId lane_id = 0;
  double lane_s_m = 0.0;        ///< [m] on that lane
  double stop_route_s_m = 0.0;  ///< [m] route s of the stop point
  std::size_t node_index = 0;   ///< index into RiskResult::nodes
};

/// An occluded stretch on a pedestrian approach line, in the line's frame (u grows toward the
/// route; u = 0 at distance reach_m from the route, u = reach_m on the route path).
struct PedestrianRun {
  double u_start_m = 0.0;  ///< [m]
  double u_end_m = 0.0;    ///< [m]
  /// [-] share of the line's route step the run's transect stands for (1 / transects_per_line);
  /// runs of different transects may overlap in u.
  double weight = 1.0;
};

/// Straight line along which phantom pedestrians walk to their closest route point (paper IV-D-3):
/// perpendicular to the route at route_s_m on one side.
struct PedestrianLine {
  double route_s_m = 0.0;              ///< [m] route s of the target point
  int side = 1;                        ///< +1 left of the route, -1 right
  Position2d route_point_m{0.0, 0.0};  ///< [m] target point on the route path
  Vector2d toward_route{0.0, -1.0};    ///< unit direction of walking
  double reach_m = 0.0;                ///< [m] v_ped_max * T_pred
  std::vector<PedestrianRun> runs;     ///< occluded runs of all its transects, ordered by u start
  /// Map-frame point at line coordinate u.
  Position2d pointAt(double u_m) const { return route_point_m - (reach_m - u_m) * toward_route; }
};

/// Phantom pedestrian zone (paper eq. PPZ): occluded cells within v_ped T_pred of the route ahead
/// of the ego's front (EgoState::length_m / 2 ahead of its route s) up to the filter distance,
/// sampled as approach lines one route step apart, each the average of transects spread across
/// its step (RiskOptions::pedestrian_transect_spacing_m).
struct PedestrianZone {
  double v_max_mps = 0.0;             ///< [m/s]
  double t_pred_s = 0.0;              ///< [s]
  double reach_m = 0.0;               ///< [m] v_max * T_pred
  double line_spacing_m = 0.5;        ///< [m] route distance between lines
  int transects_per_line = 1;         ///< transects each line averages over its route step
  bool set_based = false;             ///< risk 1 wherever reachable (set-based baseline)
  std::vector<PedestrianLine> lines;  ///< only lines with at least one occluded run
  /// Risk along a line at u: sum over its runs of weight (u_e - u_s) g(u) (SRQ) or 1 if
  /// reachable.
  double lineRisk(const PedestrianLine& line, double u_m) const;
};

/// The phantom agent zone of one frame.
struct PhantomZones {
  std::vector<DynamicPvs> dynamic_pvs;  ///< kept after the filter
  std::size_t filtered_pvs_count = 0;   ///< dropped by the static-node / distance filter
  std::optional<StaticPvs> static_pvs;
  PedestrianZone ppz;
};

/// Paper IV-B with the filter of IV-D: static PVS from the first relevant static node, a dynamic
/// PVS per relevant dynamic node that ends an occluded stretch (walking upstream through
/// predecessors; at a fork the longest occluded branch), conflict-point filter, and the PPZ.
/// @param nodes the output of findNodes(scene).
PhantomZones inferPhantomZones(const RiskScene& scene, const std::vector<IntersectingNode>& nodes);

/// The phantom pedestrian zone alone (used by every method).
PedestrianZone phantomPedestrianZone(const RiskScene& scene);

}  // namespace srq::risk
