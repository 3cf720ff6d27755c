#pragma once
// Baseline 3 of the paper: the set-based over-approximation after Koschi & Althoff 2020
// ("Set-based prediction of traffic participants considering occlusions and traffic rules").

#include "srq/risk/risk_result.hpp"
#include "srq/risk/risk_scene.hpp"

namespace srq::risk {

/// Every occluded stretch of every lane near the ego whose reachable set (the stretch extended by
/// v_max T_pred along every successor branch, over the full lane width) meets the route corridor
/// ahead of the ego counts fully: risk 1 over that set, no quantification. Pedestrians: 1 along
/// every approach line with an occluded run. The static stop point is the first relevant static
/// node as in SRQ (Koschi's static edges).
RiskResult assessSetBased(const RiskScene& scene);

}  // namespace srq::risk
