#pragma once
// Baseline 2 of the paper: the particle method after Yu et al. 2019 ("Occlusion-aware risk
// assessment for autonomous driving in urban environments", RA-L 2019), restricted to lanes.
//
// Two entry points:
//  - assessParticles(): one frame on its own. Particles are drawn afresh, uniform over the
//    occluded lane stretches and over speed [0, v_max]; this is a Monte Carlo estimate of SRQ's
//    own reachability integral (Park et al., RA-L 2023, IV-C) and converges to it.
//  - updateParticleFilter(): the filter Yu et al. describe. The particles live in the map frame
//    (lane id, lane s, speed) and are carried from frame to frame: propagated along the lane
//    graph by v dt, removed where the frame's raster is VISIBLE (what becomes visible reweights
//    the belief), replenished where occluded lane enters the tracked window for the first time
//    or flows in across its upstream edge, and resampled to a bounded count. The risk is then
//    estimated from the surviving particles exactly as assessParticles does (same DynamicPvs
//    fields, PvsModel::kParticles). docs/particle_filter.md describes the belief and its rules.
//
// Both are pure: the filter's state is a plain value, copied between frames.

#include <cstdint>
#include <vector>

#include "srq/risk/occlusion_memory.hpp"
#include "srq/risk/risk_result.hpp"
#include "srq/risk/risk_scene.hpp"

namespace srq::risk {

/// Every occluded stretch of every lane near the ego (no node classification, no reachability
/// trimming) receives particles in proportion to its length, N_k = options.particle_count in
/// total, positions uniform along the stretch and speeds uniform in [0, v_max], drawn from a
/// generator seeded with options.particle_seed. Each particle is propagated along its lane graph
/// for T_pred; the share of particles of a stretch that passes each position estimates g(s), and
/// the risk is (length) * g_hat(s) * w(d) like SRQ's o(s) w(d), kept for stretches whose
/// particles reach the route corridor ahead of the ego. Deterministic for a given seed.
/// Memoryless: updateParticleFilter() is the filter across frames.
RiskResult assessParticles(const RiskScene& scene);

/// One hypothesis of a hidden vehicle, in the map frame.
struct Particle {
  LaneId lane_id = 0;
  double s_m = 0.0;     ///< [m] lane arc length
  double v_mps = 0.0;   ///< [m/s] speed along the lane, in [0, v_max]
  double weight = 0.0;  ///< [m * m/s] measure of (s, v) space the particle stands for
};

/// The part of one lane where the filter's belief is carried by its particles: sorted disjoint
/// intervals of lane s.
struct CoveredLane {
  LaneId id = 0;
  std::vector<LaneInterval> intervals;
};

/// The particle filter's state: a plain value, copied between frames. Default: no state (the next
/// update is a first frame).
struct ParticleFilterState : FrameSequenceState {
  /// The belief, grouped by lane as drawn and moved (not sorted).
  std::vector<Particle> particles;
  /// Where the belief is carried by the particles, by lane id (ascending): the tracked window of
  /// the frame, i.e. the lane stretches within the search radius of the ego (RiskOptions::
  /// search_radius_m), which the update has seen VISIBLE, seeded with particles, or found
  /// OCCUPIED. There, no particle = no hidden vehicle; outside it the prior holds (every (s, v)
  /// possible, uniform).
  std::vector<CoveredLane> covered;
  /// [m * m/s] weight of a freshly spawned particle: the reset frame's occluded length times
  /// v_max over particle_count, so new particles carry the prior density of the reset.
  double spawn_weight = 0.0;
};

/// One frame's update: the new state and the frame's risk.
struct ParticleFilterUpdate {
  ParticleFilterState state;
  RiskResult result;
  MemoryReset reset = MemoryReset::kNone;
  std::size_t removed_visible = 0;  ///< particles dropped because their cell was VISIBLE
  std::size_t spawned = 0;          ///< particles added (new coverage and inflow)
  bool resampled = false;           ///< the set exceeded particle_count and was resampled
};

/// One step of the particle filter (file comment; docs/particle_filter.md). Uses the scene's
/// vehicle raster, options.particle_count / particle_seed / vehicle_v_max_mps and the reset
/// bounds of options.memory (max_gap_s, max_ego_speed_mps, pose_jump_tolerance_m), whichever
/// options.memory.enabled says. Reset rules, checked in this order: no previous state, stamp not
/// increasing (or not finite), stamp gap above max_gap_s, pose jump, lane map changed, route
/// changed (MemoryReset values of the same name). On a reset the state restarts from this frame
/// and `result` equals assessParticles(scene) bit for bit (same draws in the same order).
/// Deterministic: frame k after a reset draws from a generator seeded with particle_seed and k.
/// The scene's map must be the one the state was built on (checked through its key).
ParticleFilterUpdate updateParticleFilter(const ParticleFilterState& previous,
                                          const RiskScene& scene, double stamp_s);

}  // namespace srq::risk
