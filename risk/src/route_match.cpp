#include "srq/risk/route_match.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "srq/base/errors.hpp"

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
  std::array<char, 96> buf{};
  std::snprintf(buf.data(), buf.size(), "frame %zu (stamp %.3f s)", k, p.stamp_s);
  return buf.data();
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
  std::array<char, 200> buf{};
  if (outside_m > o.end_tolerance_m) {
    std::snprintf(buf.data(), buf.size(), "lane %lld: %.2f m beyond its %s",
                  static_cast<long long>(lane.id), outside_m, f.s_m < 0.0 ? "start" : "end");
  } else if (lateral_m > 0.5 * lane.width_m + o.lateral_margin_m) {
    std::snprintf(buf.data(), buf.size(), "lane %lld: %.2f m to the side (half width %.2f m)",
                  static_cast<long long>(lane.id), lateral_m, 0.5 * lane.width_m);
  } else if (heading_err > o.max_heading_error_rad) {
    std::snprintf(buf.data(), buf.size(), "lane %lld: heading %.0f deg off (at most %.0f)",
                  static_cast<long long>(lane.id), degrees(heading_err),
                  degrees(o.max_heading_error_rad));
  } else {
    return Candidate{&lane, f.s_m,
                     lateral_m + o.heading_weight_m_per_rad * heading_err + outside_m};
  }
  if (reason != nullptr) {
    *reason = buf.data();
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

}  // namespace

RouteMatch matchRoute(const LaneMap& map, const std::vector<RoutePose>& poses,
                      const RouteMatchOptions& options) {
  checkOptions(options);
  if (poses.empty()) {
    throw RouteError("route auto: no ego poses to follow");
  }
  const std::size_t n = poses.size();

  // 1. Candidates of every pose.
  std::vector<std::vector<Candidate>> cand(n);
  for (std::size_t k = 0; k < n; ++k) {
    const RoutePose& p = poses[k];
    if (!std::isfinite(p.position_m.x()) || !std::isfinite(p.position_m.y()) ||
        !std::isfinite(p.yaw_rad)) {
      throw RouteError("route auto: " + poseName(k, p) + ": pose is not finite");
    }
    std::string nearest_reason;
    for (const LaneId id : map.lanesNear(p.position_m, options.search_radius_m)) {
      std::string reason;
      if (auto c = fit(map.at(id), p, options, &reason)) {
        cand[k].push_back(*c);
      } else if (nearest_reason.empty()) {
        nearest_reason = reason;
      }
    }
    if (cand[k].empty()) {
      std::array<char, 96> at{};
      std::snprintf(at.data(), at.size(), " at (%.2f, %.2f) m, heading %.0f deg", p.position_m.x(),
                    p.position_m.y(), degrees(p.yaw_rad));
      throw RouteError("route auto: " + poseName(k, p) + at.data() + " lies on no lane (" +
                       (nearest_reason.empty()
                            ? "no lane within " + std::to_string(options.search_radius_m) + " m"
                            : "nearest " + nearest_reason) +
                       "): the drive leaves the lane map; give the route by hand");
    }
  }

  // 2. Transitions: same lane, or a successor chain; bridges[k][i][j] from pose k cand i to k+1
  // cand j (nullopt: not joined).
  struct Link {
    std::vector<LaneId> between;
    bool ambiguous = false;
  };
  std::vector<std::vector<std::vector<std::optional<Link>>>> links(n > 0 ? n - 1 : 0);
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

  // 3. Forward and backward best costs (the lane of every pose chosen jointly).
  std::vector<std::vector<double>> fwd(n);
  std::vector<std::vector<std::size_t>> back(n);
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
      std::vector<LaneId> from;
      std::vector<LaneId> to;
      for (std::size_t i = 0; i < cand[k - 1].size(); ++i) {
        if (fwd[k - 1][i] < kInf) {
          from.push_back(cand[k - 1][i].lane->id);
        }
      }
      for (const Candidate& c : cand[k]) {
        to.push_back(c.lane->id);
      }
      throw RouteError("route auto: " + poseName(k - 1, poses[k - 1]) + " -> " +
                       poseName(k, poses[k]) + ": no successor chain of at most " +
                       std::to_string(options.max_bridge_lanes) + " lanes joins lane(s) " +
                       idList(from) + " to lane(s) " + idList(to) +
                       " (a lane change, a gap in the poses or in the map's successor links); "
                       "give the route by hand");
    }
  }
  std::vector<std::vector<double>> bwd(n);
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

  // 4. The best drive, first lane wins a tie (candidates are nearest first, then by id).
  std::size_t best = 0;
  for (std::size_t j = 1; j < cand[n - 1].size(); ++j) {
    if (fwd[n - 1][j] < fwd[n - 1][best]) {
      best = j;
    }
  }
  const double best_cost = fwd[n - 1][best];
  std::vector<std::size_t> chosen(n);
  chosen[n - 1] = best;
  for (std::size_t k = n - 1; k > 0; --k) {
    chosen[k - 1] = back[k][chosen[k]];
  }

  RouteMatch m;
  m.pose_lane_ids.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const LaneId id = cand[k][chosen[k]].lane->id;
    m.pose_lane_ids[k] = id;
    if (k == 0) {
      m.lane_ids.push_back(id);
      continue;
    }
    const Link& link = *links[k - 1][chosen[k - 1]][chosen[k]];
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

  // 5. Extension behind the first pose and ahead of the last along unique links.
  std::unordered_set<LaneId> on_route(m.lane_ids.begin(), m.lane_ids.end());
  {
    double covered_m = cand[0][chosen[0]].s_m;
    std::vector<LaneId> behind;
    const Lane* lane = cand[0][chosen[0]].lane;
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
  {
    const Candidate& last = cand[n - 1][chosen[n - 1]];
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

  // 6. Ambiguity: a lane off the route whose best drive through some pose is as good as the
  // route's. (Lanes on the route tie harmlessly: a pose at the join of two of its lanes.)
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t i = 0; i < cand[k].size(); ++i) {
      const double total = fwd[k][i] + bwd[k][i];
      if (!on_route.contains(cand[k][i].lane->id) &&
          total <= best_cost + options.ambiguity_margin_m) {
        std::array<char, 96> costs{};
        std::snprintf(costs.data(), costs.size(), " (cost %.3f vs %.3f m)", best_cost, total);
        throw RouteError("route auto: " + poseName(k, poses[k]) + ": lanes " +
                         std::to_string(m.pose_lane_ids[k]) + " and " +
                         std::to_string(cand[k][i].lane->id) + " fit the drive equally well" +
                         costs.data() +
                         "; the poses do not tell which was driven; give the route by hand");
      }
    }
  }
  return m;
}

}  // namespace srq
