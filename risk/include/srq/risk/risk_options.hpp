#pragma once
// Parameters of the risk stage (paper IV-A..IV-D) and the method selector. Every value the paper
// does not fix has a default here with its unit and where it comes from.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "srq/base/errors.hpp"

namespace srq::risk {

/// Which risk model assessRisk() runs: the paper's SRQ or one of its two baselines.
enum class RiskMethod {
  kSrq,        ///< simplified reachability quantification (paper IV)
  kParticles,  ///< particle method after Yu et al. 2019 (paper V-A baseline 2)
  kSetBased,   ///< set-based over-approximation after Koschi & Althoff 2020 (baseline 3)
};

/// "srq", "particles", "set-based".
std::string_view toString(RiskMethod method);
/// Inverse of toString, exact: nullopt for anything else (near misses such as "particle" or
/// "set_based" included, so a typo is an error rather than a silently chosen method).
std::optional<RiskMethod> parseRiskMethod(std::string_view text);

/// Options of the occlusion memory (risk/occlusion_memory.hpp, docs/occlusion_memory.md;
/// `risk.memory:` in the srq YAML config).
struct OcclusionMemoryOptions : Validatable<OcclusionMemoryOptions> {
  /// Track phantom space across frames. Default false: every frame is assessed on its own, the
  /// paper's memoryless method (the eval's `proposed`); `proposed-memory` turns it on.
  bool enabled = false;
  /// [s] a stamp gap above this resets the memory: over a longer gap a dropped stretch of scans
  /// says nothing about what happened in between, and frames are 0.1 s apart at 10 Hz. 0.5 s =
  /// five lost frames.
  double max_gap_s = 0.5;
  /// [m/s] bound on the ego's speed for the pose-jump rule: a move of more than
  /// max_ego_speed_mps * dt + pose_jump_tolerance_m between two frames is a relocalisation, and
  /// the earlier rasters were placed with the wrong pose. 30 m/s = 108 km/h, above any urban
  /// speed.
  double max_ego_speed_mps = 30.0;
  /// [m] slack of the pose-jump rule for localisation noise (1 m).
  double pose_jump_tolerance_m = 1.0;
  /// [m] the pedestrian memory covers the route from the ego to the filter distance ahead plus
  /// this, widened by v_ped T_pred plus this (where the phantom pedestrian zone reads, and some
  /// history for cells it will read next); outside it every unseen cell stays possible. 5 m: a
  /// pedestrian needs 3 s to cross it, as long as T_pred.
  double pedestrian_margin_m = 5.0;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Options of the risk stage. Defaults are documented in place.
struct RiskOptions : Validatable<RiskOptions> {
  /// [s] prediction horizon T_pred: a phantom appearing later than this can still be avoided. Not
  /// fixed by the paper; 3 s covers perception + planning latency plus a braking reaction.
  double t_pred_s = 3.0;
  /// [m/s] maximum speed v_max of a phantom vehicle. 12.5 m/s = 45 km/h = 1.5 x an urban 30 km/h
  /// limit (paper V: occluded agents drive at up to 1.5 x the road speed limit).
  double vehicle_v_max_mps = 12.5;
  /// [m/s] maximum speed of a phantom pedestrian: 6 km/h (paper V: pedestrians at 4-6 km/h).
  double pedestrian_v_max_mps = 6.0 / 3.6;

  /// [m] step at which lane centerlines are sampled against the raster (0.5 m).
  double node_step_m = 0.5;
  /// [m] lanes whose centerline passes within this distance of the ego are searched for nodes.
  /// 60 m covers the filter distance at urban speeds plus v_max * T_pred upstream.
  double search_radius_m = 60.0;
  /// [m] nodes closer than this to an occupied cell are excluded: no agent fits there
  /// (paper IV-A-1). Half a typical vehicle-to-vehicle gap in a parking row.
  double node_clearance_m = 0.5;
  /// [deg] a node is static (paper eq. S) only if its lane runs the route's way: the angle
  /// between the lane's and the route's direction at the node is at most this. A phantom on an
  /// oncoming or crossing lane inside the corridor is not one the ego follows and stops behind;
  /// it stays a dynamic node. 45 deg: lanes merging into or splitting from the route still count.
  double static_max_heading_deg = 45.0;
  /// [m] a node is static (paper eq. S) only if the occluded stretch of its lane on the node's
  /// hidden side (downstream of a visible->occluded node, upstream of an occluded->visible one;
  /// occupied samples count as hidden, a stretch that reaches the lane's end counts as long
  /// enough) is at least this long. The static PVS is a vehicle assumed stopped at the node
  /// (paper IV-B-1, IV-C): a vehicle longer than the stretch would stand on VISIBLE centreline
  /// samples, where the scan proves it would have been seen, so a shorter stretch cannot hide
  /// it (paper IV-A-1 likewise drops nodes where no agent fits). A lidar's blind ring beside the
  /// ego (no beam comes below the target height within ~1.5 m of the sensor) gives such slivers
  /// on every lane that leaves the ego's body. 2.5 m: below the shortest passenger car (~2.7 m),
  /// the class the vehicle raster's target height stands for; 0 turns the rule off.
  double static_min_hidden_length_m = 2.5;

  /// [m/s^2] ego maximum acceleration for its forward reachable set FRS(x_ego, T_pred) along the
  /// route (paper IV-A-2: static nodes). 2 m/s^2 is a comfortable urban acceleration.
  double ego_max_accel_mps2 = 2.0;
  /// [m] added to half the route lane width to get the route corridor a phantom must enter to
  /// conflict with the route (0: the corridor is the route lane itself).
  double corridor_margin_m = 0.0;

  /// [-] share of a phantom's lateral deviation inside its lane: sigma = (w/2) / Z(1 - (1-c)/2)
  /// (paper IV-D: 90 %).
  double lateral_confidence = 0.9;
  /// [sigma] the lateral density w(d) is evaluated out to this many sigmas (beyond: 0). 3 sigma
  /// keeps 99.7 % of the mass and stops at about one lane width for a 3.5 m lane.
  double lateral_cutoff_sigma = 3.0;

  /// [s] filter: dynamic PVS (and phantom pedestrians) whose conflict point lies farther ahead
  /// than max(filter_min_distance_m, filter_time_s * ego speed) are dropped (paper IV-D: "a
  /// threshold distance proportional to the current velocity"). 5 s of travel.
  double filter_time_s = 5.0;
  /// [m] lower bound of the filter distance so that a stopped ego still sees nearby risk.
  double filter_min_distance_m = 25.0;

  /// Assess phantom pedestrians (paper IV-B-3, IV-D-3).
  bool pedestrians_enabled = true;
  /// True: a phantom pedestrian counts only where it can walk to the route within v_ped T_pred
  /// through cells that are not OCCUPIED (the route's backward reachable set on the raster), so
  /// the unseen inside of a building or van behind the facade a lidar saw is no phantom space
  /// unless a way around is short enough. False (the paper's eq. PPZ as drawn): every OCCLUDED
  /// cell on a straight approach line within v_ped T_pred counts, walls or not. Default true:
  /// with lidar sensing the straight lines count the unseen insides of the facades the lidar saw
  /// (2x the footprint time in the street-parking scenario); with the pedestrian law's c_th
  /// 1 / 20 m^4/s the two sensing modes then behave alike within 1.09x (100 lidar runs against
  /// 500 with footprints) and both stay collision-free (eval/README.md "Table 1 at the shipped
  /// calibration").
  /// How an inside is decided: only OCCUPIED cells wall it in, nothing closes the gaps between
  /// them. A facade seen at a grazing angle has returns metres apart (0.4 deg steps on a face
  /// 1.85 m beside the lidar: 1.5 m apart at 20 m ahead, 3.4 m at 30 m), as far apart as the
  /// gap between two parked vans a child steps out of, and the scan cannot tell the two apart,
  /// so such an inside stays phantom space until the facade is seen closed from nearer.
  bool pedestrian_geodesic_reach = true;
  /// [m] side of the smallest square a phantom pedestrian needs: an OCCLUDED cell counts only if
  /// it lies in a block of k x k cells that are all OCCLUDED (or outside the raster), k the
  /// cells such a square always spans, ceil(side / resolution). A narrower hidden sliver (a
  /// row of cells between beams, the lidar's blind ring beside the body) cannot hide one.
  /// 0.25 m: the torso depth of a small child, the class the pedestrian raster's 1.0 m target
  /// height stands for; 0.2 m cells give k = 2, 0.4 m cells k = 1 (no test); 0 turns it off.
  double pedestrian_footprint_m = 0.25;
  /// [m] step of the route risk profile and of the pedestrian approach lines (one per step).
  double route_step_m = 0.5;
  /// [m] largest route distance between the transects a pedestrian approach line averages. One
  /// transect per line (spacing >= route_step_m, the default: the paper's sampling) reads the
  /// 0.2 m raster one step apart, so the pedestrian route risk integral carries a sampling error
  /// that does not shrink with the step (AV2 sample: 14.98, 13.28, 13.99, 13.62 m^4/s at 0.5,
  /// 0.25, 0.125, 0.0625 m). Below the step, each line stands for its step and averages
  /// ceil(route_step_m / spacing) transects spread evenly across it, each weighted by its share
  /// of the step inside [ego front, filter distance]; at 0.1 m the integral is 13.49, 13.48,
  /// 13.47, 13.59 m^4/s at those steps (the risk-units test), for 2x the risk stage's time at
  /// the 0.5 m step (srq_risk_bench). The set-based baseline keeps one transect (an indicator).
  double pedestrian_transect_spacing_m = 0.5;

  /// [-] particle baseline: total number of particles N_k (paper V-D: N_k <= 4e4).
  int particle_count = 40000;
  /// Particle baseline: seed of its random generator (deterministic results).
  std::uint64_t particle_seed = 1;

  /// Occlusion memory across frames (FramePipeline and the eval's `proposed-memory`); off by
  /// default. Its speed bounds are vehicle_v_max_mps and pedestrian_v_max_mps above.
  OcclusionMemoryOptions memory;

  /// [m] the filter distance at ego speed ego_speed_mps: max(filter_min_distance_m,
  /// filter_time_s * speed).
  double filterDistance_m(double ego_speed_mps) const;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

}  // namespace srq::risk
