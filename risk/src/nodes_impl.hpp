#pragma once
// Private to risk/src: node search with the bookkeeping assessRisk reports.

#include <optional>
#include <vector>

#include "srq/risk/nodes.hpp"
#include "srq/risk/risk_result.hpp"

namespace srq::risk::detail {

struct NodeSearch {
  std::vector<IntersectingNode> nodes;
  std::size_t excluded = 0;                 // dropped by the clearance rule
  std::optional<std::size_t> first_static;  // index of the relevant static node
};

NodeSearch searchNodes(const RiskScene& scene);
/// searchNodes() into `r`: its nodes and the count the clearance rule dropped.
void addNodes(const RiskScene& scene, RiskResult& r);

}  // namespace srq::risk::detail
