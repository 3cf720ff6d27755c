#pragma once
// Baseline 2 of the paper: the particle method after Yu et al. 2019 ("Occlusion-aware risk
// assessment for autonomous driving in urban environments", RA-L 2019), restricted to lanes.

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
RiskResult assessParticles(const RiskScene& scene);

}  // namespace srq::risk
