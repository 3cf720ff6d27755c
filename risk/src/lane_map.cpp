#include "srq/risk/lane_map.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "srq/risk/errors.hpp"

namespace srq {
namespace {

void addUnique(std::vector<LaneId>& ids, LaneId id) {
  if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
    ids.push_back(id);
  }
}

std::string laneLabel(const std::string& source, LaneId id) {
  return source + ": lane " + std::to_string(id);
}

}  // namespace

LaneMap::LaneMap(std::vector<Lane> lanes, const std::string& source) : lanes_(std::move(lanes)) {
  index_.reserve(lanes_.size());
  for (std::size_t i = 0; i < lanes_.size(); ++i) {
    const Lane& lane = lanes_[i];
    if (!index_.emplace(lane.id, i).second) {
      throw ValidationError(laneLabel(source, lane.id) + ": duplicate lane id");
    }
    if (!std::isfinite(lane.width_m) || lane.width_m <= 0.0) {
      throw ValidationError(laneLabel(source, lane.id) + ": width_m must be > 0, got " +
                            std::to_string(lane.width_m));
    }
    if (lane.centerline.points().size() < 2) {
      throw ValidationError(laneLabel(source, lane.id) + ": centerline has fewer than 2 points");
    }
    if (!std::isfinite(lane.speed_limit_mps) || lane.speed_limit_mps <= 0.0) {
      throw ValidationError(laneLabel(source, lane.id) + ": speed_limit_mps must be > 0");
    }
  }
  for (const Lane& lane : lanes_) {
    for (LaneId s : lane.successors) {
      if (!index_.contains(s)) {
        throw ValidationError(laneLabel(source, lane.id) + ": successor " + std::to_string(s) +
                              " is not in the map");
      }
    }
    for (LaneId p : lane.predecessors) {
      if (!index_.contains(p)) {
        throw ValidationError(laneLabel(source, lane.id) + ": predecessor " + std::to_string(p) +
                              " is not in the map");
      }
    }
  }
  // Make links mutual: a successor edge implies the reverse predecessor edge and vice versa.
  for (std::size_t i = 0; i < lanes_.size(); ++i) {
    const LaneId id = lanes_[i].id;
    const std::vector<LaneId> succ = lanes_[i].successors;
    for (LaneId s : succ) {
      addUnique(lanes_[index_.at(s)].predecessors, id);
    }
    const std::vector<LaneId> pred = lanes_[i].predecessors;
    for (LaneId p : pred) {
      addUnique(lanes_[index_.at(p)].successors, id);
    }
  }
}

const Lane* LaneMap::find(LaneId id) const {
  const auto it = index_.find(id);
  return it == index_.end() ? nullptr : &lanes_[it->second];
}

const Lane& LaneMap::at(LaneId id) const {
  const Lane* lane = find(id);
  if (lane == nullptr) {
    throw ValidationError("lane map: no lane with id " + std::to_string(id));
  }
  return *lane;
}

std::vector<LaneId> LaneMap::lanesNear(const Position2d& p, double radius_m) const {
  std::vector<std::pair<double, LaneId>> hits;
  for (const Lane& lane : lanes_) {
    const double d = lane.centerline.distanceTo(p);
    if (d <= radius_m) {
      hits.emplace_back(d, lane.id);
    }
  }
  std::sort(hits.begin(), hits.end());
  std::vector<LaneId> out;
  out.reserve(hits.size());
  for (const auto& h : hits) {
    out.push_back(h.second);
  }
  return out;
}

}  // namespace srq
