#include "srq/risk/route_match.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"

namespace srq {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double wrapAngle(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0.0) {
    a += 2.0 * std::numbers::pi;
  }
  return a - std::numbers::pi;
}

double degrees(double rad) { return rad * 180.0 / std::numbers::pi; }

/// "frame 3 (stamp 12.300 s)": how errors name a pose.
std::string poseName(std::size_t k, const RoutePose& p) {
  return formatted("frame %zu (stamp %.3f s)", k, p.stamp_s);
}

std::string idList(const std::vector<LaneId>& ids) {
  std::string s;
  for (const LaneId id : ids) {
    s += (s.empty() ? "" : ", ") + std::to_string(id);
  }
  return s;
}

/// One lane a pose may lie on.
struct Candidate {
  const Lane* lane = nullptr;
  double s_m = 0.0;     ///< [m] the pose's arc length on the lane
  double cost_m = 0.0;  ///< [m] lateral + weighted heading error + distance outside the ends
};

/// How well a pose fits one lane; `reason` says why it does not when the result is empty.
std::optional<Candidate> fit(const Lane& lane, const RoutePose& pose, const RouteMatchOptions& o,
                             std::string* reason) {
  const FrenetPoint f = lane.centerline.project(pose.position_m);
  const double length = lane.centerline.length_m();
  const double outside_m = std::max({0.0, -f.s_m, f.s_m - length});
  const double lateral_m = std::abs(f.d_m);
  const double heading_err =
      std::abs(wrapAngle(pose.yaw_rad - lane.centerline.headingAt(std::clamp(f.s_m, 0.0, length))));
  std::string why;
  if (outside_m > o.end_tolerance_m) {
    why = formatted("lane %lld: %.2f m beyond its %s", static_cast<long long>(lane.id), outside_m,
                    f.s_m < 0.0 ? "start" : "end");
  } else if (lateral_m > 0.5 * lane.width_m + o.lateral_margin_m) {
    why = formatted("lane %lld: %.2f m to the side (half width %.2f m)",
                    static_cast<long long>(lane.id), lateral_m, 0.5 * lane.width_m);
  } else if (heading_err > o.max_heading_error_rad) {
    why =
        formatted("lane %lld: heading %.0f deg off (at most %.0f)", static_cast<long long>(lane.id),
                  degrees(heading_err), degrees(o.max_heading_error_rad));
  } else {
    return Candidate{&lane, f.s_m,
                     lateral_m + o.heading_weight_m_per_rad * heading_err + outside_m};
  }
  if (reason != nullptr) {
    *reason = why;
  }
  return std::nullopt;
}

/// Shortest successor chains from `from` to `to` with at most max_between lanes between them.
/// @returns the lanes strictly between (empty when `to` is a direct successor), or nullopt when
///          no chain is short enough; `ambiguous` is set when two different chains of that
///          shortest length exist.
std::optional<std::vector<LaneId>> bridge(const LaneMap& map, LaneId from, LaneId to,
                                          std::size_t max_between, bool& ambiguous) {
  ambiguous = false;
  // Breadth-first over successor links; each node remembers its parent and how many shortest
  // chains reach it (2 means "at least two").
  struct Visit {
    LaneId parent = 0;
    std::size_t depth = 0;
    int paths = 0;
  };
  std::unordered_map<LaneId, Visit> seen;
  std::deque<LaneId> queue;
  seen[from] = Visit{from, 0, 1};
  queue.push_back(from);
  while (!queue.empty()) {
    const LaneId id = queue.front();
    queue.pop_front();
    const Visit v = seen.at(id);
    if (v.depth > max_between) {
      break;
    }
    for (const LaneId next : map.at(id).successors) {
      auto it = seen.find(next);
      if (it == seen.end()) {
        seen[next] = Visit{id, v.depth + 1, v.paths};
        if (next != to) {
          queue.push_back(next);
        }
      } else if (it->second.depth == v.depth + 1 && next != from) {
        it->second.paths = std::min(2, it->second.paths + v.paths);
      }
    }
  }
  const auto it = seen.find(to);
  if (it == seen.end() || it->second.depth == 0 || it->second.depth > max_between + 1) {
    return std::nullopt;
  }
  ambiguous = it->second.paths > 1;
  std::vector<LaneId> between;
  for (LaneId id = it->second.parent; id != from; id = seen.at(id).parent) {
    between.push_back(id);
  }
  std::reverse(between.begin(), between.end());
  return between;
}

void checkOptions(const RouteMatchOptions& o) {
  const auto bad = [](double v) { return !std::isfinite(v) || v < 0.0; };
  if (bad(o.search_radius_m) || o.search_radius_m == 0.0) {
    throw InvalidArgument("route match: search_radius_m must be finite and > 0");
  }
  if (bad(o.lateral_margin_m) || bad(o.max_heading_error_rad) || bad(o.end_tolerance_m) ||
      bad(o.heading_weight_m_per_rad) || bad(o.ambiguity_margin_m) || bad(o.extend_ahead_m) ||
      bad(o.extend_behind_m)) {
    throw InvalidArgument("route match: every option must be finite and >= 0");
  }
}

// The steps of matchRoute, in the order it runs them.

/// The candidates of pose k, nearest first. @throws RouteError when the pose is not finite or
/// lies on no lane.
std::vector<Candidate> poseCandidates(const LaneMap& map, std::size_t k, const RoutePose& p,
                                      const RouteMatchOptions& options) {
  if (!std::isfinite(p.position_m.x()) || !std::isfinite(p.position_m.y()) ||
      !std::isfinite(p.yaw_rad)) {
    throw RouteError("route auto: " + poseName(k, p) + ": pose is not finite");
  }
  std::vector<Candidate> cand;
  std::string nearest_reason;
  for (const LaneId id : map.lanesNear(p.position_m, options.search_radius_m)) {
    std::string reason;
    if (auto c = fit(map.at(id), p, options, &reason)) {
      cand.push_back(*c);
    } else if (nearest_reason.empty()) {
      nearest_reason = reason;
    }
  }
  if (cand.empty()) {
    const std::string at = formatted(" at (%.2f, %.2f) m, heading %.0f deg", p.position_m.x(),
                                     p.position_m.y(), degrees(p.yaw_rad));
    throw RouteError("route auto: " + poseName(k, p) + at + " lies on no lane (" +
                     (nearest_reason.empty()
                          ? "no lane within " + std::to_string(options.search_radius_m) + " m"
                          : "nearest " + nearest_reason) +
                     "): the drive leaves the lane map; give the route by hand");
  }
  return cand;
}

/// A transition from a candidate of one pose to one of the next: the lanes strictly between.
struct Link {
  std::vector<LaneId> between;
  bool ambiguous = false;
};

/// The lane of every pose chosen jointly: candidates per pose, links between those of
/// consecutive poses (links[k][i][j] from pose k cand i to k+1 cand j; nullopt: not joined),
/// the best cost from the first pose to each candidate (fwd, with its predecessor in back) and
/// from each candidate to the last pose (bwd).
struct Trellis {
  std::vector<std::vector<Candidate>> cand;
  std::vector<std::vector<std::vector<std::optional<Link>>>> links;
  std::vector<std::vector<double>> fwd;
  std::vector<std::vector<std::size_t>> back;
  std::vector<std::vector<double>> bwd;
};

/// Transitions: same lane, or a successor chain of at most max_bridge_lanes lanes.
void linkCandidates(const LaneMap& map, const RouteMatchOptions& options, Trellis& t) {
  const std::size_t n = t.cand.size();
  const auto& cand = t.cand;
  auto& links = t.links;
  links.resize(n > 0 ? n - 1 : 0);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    links[k].assign(cand[k].size(), std::vector<std::optional<Link>>(cand[k + 1].size()));
    for (std::size_t i = 0; i < cand[k].size(); ++i) {
      for (std::size_t j = 0; j < cand[k + 1].size(); ++j) {
        const LaneId a = cand[k][i].lane->id;
        const LaneId b = cand[k + 1][j].lane->id;
        if (a == b) {
          links[k][i][j] = Link{};
          continue;
        }
        bool ambiguous = false;
        if (auto between = bridge(map, a, b, options.max_bridge_lanes, ambiguous)) {
          links[k][i][j] = Link{std::move(*between), ambiguous};
        }
      }
    }
  }
}

/// @throws RouteError: no candidate of pose k is joined to a reachable one of pose k - 1.
[[noreturn]] void throwUnjoined(const std::vector<RoutePose>& poses, std::size_t k,
                                const RouteMatchOptions& options, const Trellis& t) {
  std::vector<LaneId> from;
  std::vector<LaneId> to;
  for (std::size_t i = 0; i < t.cand[k - 1].size(); ++i) {
    if (t.fwd[k - 1][i] < kInf) {
      from.push_back(t.cand[k - 1][i].lane->id);
    }
  }
  for (const Candidate& c : t.cand[k]) {
    to.push_back(c.lane->id);
  }
  throw RouteError("route auto: " + poseName(k - 1, poses[k - 1]) + " -> " + poseName(k, poses[k]) +
                   ": no successor chain of at most " + std::to_string(options.max_bridge_lanes) +
                   " lanes joins lane(s) " + idList(from) + " to lane(s) " + idList(to) +
                   " (a lane change, a gap in the poses or in the map's successor links); "
                   "give the route by hand");
}

/// Forward best costs and back pointers. @throws RouteError when a pose cannot be reached.
void forwardCosts(const std::vector<RoutePose>& poses, const RouteMatchOptions& options,
                  Trellis& t) {
  const std::size_t n = t.cand.size();
  const auto& cand = t.cand;
  const auto& links = t.links;
  auto& fwd = t.fwd;
  auto& back = t.back;
  fwd.resize(n);
  back.resize(n);
  fwd[0].resize(cand[0].size());
  back[0].assign(cand[0].size(), 0);
  for (std::size_t i = 0; i < cand[0].size(); ++i) {
    fwd[0][i] = cand[0][i].cost_m;
  }
  for (std::size_t k = 1; k < n; ++k) {
    fwd[k].assign(cand[k].size(), kInf);
    back[k].assign(cand[k].size(), 0);
    bool any = false;
    for (std::size_t j = 0; j < cand[k].size(); ++j) {
      for (std::size_t i = 0; i < cand[k - 1].size(); ++i) {
        if (links[k - 1][i][j] && fwd[k - 1][i] + cand[k][j].cost_m < fwd[k][j]) {
          fwd[k][j] = fwd[k - 1][i] + cand[k][j].cost_m;
          back[k][j] = i;
        }
      }
      any = any || fwd[k][j] < kInf;
    }
    if (!any) {
      throwUnjoined(poses, k, options, t);
    }
  }
}

/// Backward best costs: from each candidate to the last pose.
void backwardCosts(Trellis& t) {
  const std::size_t n = t.cand.size();
  const auto& cand = t.cand;
  const auto& links = t.links;
  auto& bwd = t.bwd;
  bwd.resize(n);
  bwd[n - 1].assign(cand[n - 1].size(), 0.0);
  for (std::size_t k = n - 1; k-- > 0;) {
    bwd[k].assign(cand[k].size(), kInf);
    for (std::size_t i = 0; i < cand[k].size(); ++i) {
      for (std::size_t j = 0; j < cand[k + 1].size(); ++j) {
        if (links[k][i][j]) {
          bwd[k][i] = std::min(bwd[k][i], cand[k + 1][j].cost_m + bwd[k + 1][j]);
        }
      }
    }
  }
}

/// The best drive's candidate per pose, first lane wins a tie (candidates are nearest first,
/// then by id).
std::vector<std::size_t> bestDrive(const Trellis& t) {
  const std::size_t n = t.cand.size();
  std::size_t best = 0;
  for (std::size_t j = 1; j < t.cand[n - 1].size(); ++j) {
    if (t.fwd[n - 1][j] < t.fwd[n - 1][best]) {
      best = j;
    }
  }
  std::vector<std::size_t> chosen(n);
  chosen[n - 1] = best;
  for (std::size_t k = n - 1; k > 0; --k) {
    chosen[k - 1] = t.back[k][chosen[k]];
  }
  return chosen;
}

/// The route through the chosen lanes with the bridges between them. @throws RouteError when
/// a chosen bridge is ambiguous.
RouteMatch chainLanes(const std::vector<RoutePose>& poses, const Trellis& t,
                      const std::vector<std::size_t>& chosen) {
  const std::size_t n = t.cand.size();
  RouteMatch m;
  m.pose_lane_ids.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const LaneId id = t.cand[k][chosen[k]].lane->id;
    m.pose_lane_ids[k] = id;
    if (k == 0) {
      m.lane_ids.push_back(id);
      continue;
    }
    const Link& link = *t.links[k - 1][chosen[k - 1]][chosen[k]];
    if (link.ambiguous) {
      throw RouteError("route auto: " + poseName(k - 1, poses[k - 1]) + " -> " +
                       poseName(k, poses[k]) +
                       ": two successor chains of the same length join "
                       "lane " +
                       std::to_string(m.pose_lane_ids[k - 1]) + " to lane " + std::to_string(id) +
                       "; the poses are too sparse to tell which was driven");
    }
    if (id != m.lane_ids.back()) {
      m.lane_ids.insert(m.lane_ids.end(), link.between.begin(), link.between.end());
      m.lane_ids.push_back(id);
    }
  }
  m.first_driven = 0;
  m.last_driven = m.lane_ids.size() - 1;
  return m;
}

/// Extends m behind the first pose (candidate `first`) along unique predecessor links.
void extendBehind(const LaneMap& map, const Candidate& first, const RouteMatchOptions& options,
                  std::unordered_set<LaneId>& on_route, RouteMatch& m) {
  double covered_m = first.s_m;
  std::vector<LaneId> behind;
  const Lane* lane = first.lane;
  while (covered_m < options.extend_behind_m && lane->predecessors.size() == 1 &&
         !on_route.contains(lane->predecessors.front())) {
    lane = &map.at(lane->predecessors.front());
    behind.push_back(lane->id);
    on_route.insert(lane->id);
    covered_m += lane->centerline.length_m();
  }
  m.lane_ids.insert(m.lane_ids.begin(), behind.rbegin(), behind.rend());
  m.first_driven = behind.size();
  m.last_driven += behind.size();
}

/// Extends m ahead of the last pose (candidate `last`) along unique successor links; says in
/// ahead_note why it stopped short.
void extendAhead(const LaneMap& map, const Candidate& last, const RouteMatchOptions& options,
                 std::unordered_set<LaneId>& on_route, RouteMatch& m) {
  double covered_m = last.lane->centerline.length_m() - last.s_m;
  const Lane* lane = last.lane;
  while (covered_m < options.extend_ahead_m) {
    if (lane->successors.empty()) {
      m.ahead_note = "lane " + std::to_string(lane->id) + " has no successor (end of the map)";
      break;
    }
    if (lane->successors.size() > 1) {
      m.ahead_note = "lane " + std::to_string(lane->id) + " branches (successors " +
                     idList(lane->successors) + "): the drive does not say which follows";
      break;
    }
    if (on_route.contains(lane->successors.front())) {
      m.ahead_note = "lane " + std::to_string(lane->id) + " leads back onto the route (a loop)";
      break;
    }
    lane = &map.at(lane->successors.front());
    m.lane_ids.push_back(lane->id);
    on_route.insert(lane->id);
    covered_m += lane->centerline.length_m();
  }
}

/// Ambiguity: a lane off the route whose best drive through some pose is as good as the
/// route's. (Lanes on the route tie harmlessly: a pose at the join of two of its lanes.)
/// @throws RouteError naming the pose and both lanes.
void checkAmbiguity(const std::vector<RoutePose>& poses, const RouteMatchOptions& options,
                    const Trellis& t, const std::unordered_set<LaneId>& on_route, double best_cost,
                    const RouteMatch& m) {
  for (std::size_t k = 0; k < t.cand.size(); ++k) {
    for (std::size_t i = 0; i < t.cand[k].size(); ++i) {
      const double total = t.fwd[k][i] + t.bwd[k][i];
      if (!on_route.contains(t.cand[k][i].lane->id) &&
          total <= best_cost + options.ambiguity_margin_m) {
        const std::string costs = formatted(" (cost %.3f vs %.3f m)", best_cost, total);
        throw RouteError("route auto: " + poseName(k, poses[k]) + ": lanes " +
                         std::to_string(m.pose_lane_ids[k]) + " and " +
                         std::to_string(t.cand[k][i].lane->id) + " fit the drive equally well" +
                         costs +
                         "; the poses do not tell which was driven; give the route by hand");
      }
    }
  }
}

}  // namespace

RouteMatch matchRoute(const LaneMap& map, const std::vector<RoutePose>& poses,
                      const RouteMatchOptions& options) {
  checkOptions(options);
  if (poses.empty()) {
    throw RouteError("route auto: no ego poses to follow");
  }
  const std::size_t n = poses.size();

  // 1. Candidates of every pose.
  Trellis t;
  t.cand.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    t.cand[k] = poseCandidates(map, k, poses[k], options);
  }
  // 2. Transitions.
  linkCandidates(map, options, t);
  // 3. Forward and backward best costs (the lane of every pose chosen jointly).
  forwardCosts(poses, options, t);
  backwardCosts(t);
  // 4. The best drive.
  const std::vector<std::size_t> chosen = bestDrive(t);
  const double best_cost = t.fwd[n - 1][chosen[n - 1]];
  RouteMatch m = chainLanes(poses, t, chosen);
  // 5. Extension behind the first pose and ahead of the last along unique links.
  std::unordered_set<LaneId> on_route(m.lane_ids.begin(), m.lane_ids.end());
  extendBehind(map, t.cand[0][chosen[0]], options, on_route, m);
  extendAhead(map, t.cand[n - 1][chosen[n - 1]], options, on_route, m);
  // 6. Ambiguity against the route.
  checkAmbiguity(poses, options, t, on_route, best_cost, m);
  return m;
}

}  // namespace srq
