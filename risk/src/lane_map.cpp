#include "srq/risk/lane_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "srq/base/errors.hpp"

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

std::int64_t bucketCoord(double x_m) {
  return static_cast<std::int64_t>(std::floor(x_m / LaneMap::kIndexCell_m));
}

// Buckets a box [lo, hi] covers, counted in doubles (no integer overflow); infinity for a box that
// is not finite or lies where bucket indices would not fit the key's 32-bit halves.
double bucketCount(const Position2d& lo, const Position2d& hi) {
  constexpr double kMaxCoord_m = 5e10;  // 2^31 buckets of 25 m is 5.4e10 m
  if (!lo.allFinite() || !hi.allFinite() || lo.cwiseAbs().maxCoeff() >= kMaxCoord_m ||
      hi.cwiseAbs().maxCoeff() >= kMaxCoord_m) {
    return std::numeric_limits<double>::infinity();
  }
  const double c = LaneMap::kIndexCell_m;
  return (std::floor(hi.x() / c) - std::floor(lo.x() / c) + 1) *
         (std::floor(hi.y() / c) - std::floor(lo.y() / c) + 1);
}

// Most buckets one centerline segment may cover in the index (a 1.6 km x 1.6 km box); a lane with
// a longer segment is kept in LaneMap::wide_ instead, so a far-off point in a map file cannot
// make the index loop over billions of buckets.
constexpr double kMaxSegmentBuckets = 4096.0;

std::uint64_t bucketKey(std::int64_t ix, std::int64_t iy) {
  // Two 32-bit halves; map coordinates stay far below 2^31 buckets (5e10 km).
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32U) |
         static_cast<std::uint64_t>(static_cast<std::uint32_t>(iy));
}

}  // namespace

std::uint64_t LaneMap::fingerprintOf(const std::vector<Lane>& lanes) {
  // A 64-bit mix (splitmix64's finaliser) over ids, links, vertex counts, lengths and end points.
  std::uint64_t h = 0x9E3779B97F4A7C15ULL;
  auto mix = [&](std::uint64_t v) {
    h ^= v + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    h ^= h >> 30;
    h *= 0xBF58476D1CE4E5B9ULL;
    h ^= h >> 27;
    h *= 0x94D049BB133111EBULL;
    h ^= h >> 31;
  };
  auto mixD = [&](double d) {
    std::uint64_t v = 0;
    static_assert(sizeof(v) == sizeof(d));
    std::memcpy(&v, &d, sizeof(d));
    mix(v);
  };
  mix(lanes.size());
  for (const Lane& l : lanes) {
    mix(static_cast<std::uint64_t>(l.id));
    for (LaneId s : l.successors) {
      mix(static_cast<std::uint64_t>(s));
    }
    const auto& pts = l.centerline.points();
    mix(pts.size());
    mixD(l.centerline.length_m());
    mixD(pts.front().x());
    mixD(pts.front().y());
    mixD(pts.back().x());
    mixD(pts.back().y());
  }
  return h;
}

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
  // Spatial index: every bucket a segment's bounding box overlaps lists the lane once.
  for (std::size_t i = 0; i < lanes_.size(); ++i) {
    const auto& pts = lanes_[i].centerline.points();
    bool wide = false;
    for (std::size_t k = 0; k + 1 < pts.size() && !wide; ++k) {
      wide = !(bucketCount(pts[k].cwiseMin(pts[k + 1]), pts[k].cwiseMax(pts[k + 1])) <=
               kMaxSegmentBuckets);
    }
    if (wide) {
      wide_.push_back(i);
      continue;
    }
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const Position2d lo = pts[k].cwiseMin(pts[k + 1]);
      const Position2d hi = pts[k].cwiseMax(pts[k + 1]);
      for (std::int64_t ix = bucketCoord(lo.x()); ix <= bucketCoord(hi.x()); ++ix) {
        for (std::int64_t iy = bucketCoord(lo.y()); iy <= bucketCoord(hi.y()); ++iy) {
          std::vector<std::size_t>& bucket = buckets_[bucketKey(ix, iy)];
          if (bucket.empty() || bucket.back() != i) {
            bucket.push_back(i);
          }
        }
      }
    }
  }
  // Make links mutual: a successor edge implies the reverse predecessor edge and vice versa.
  // Indexed: the loop writes other elements of lanes_ (through index_) while it reads this one.
  for (std::size_t i = 0; i < lanes_.size(); ++i) {  // NOLINT(modernize-loop-convert)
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
  fingerprint_ = fingerprintOf(lanes_);  // of the final links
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

std::vector<std::size_t> LaneMap::candidates(const Position2d& lo, const Position2d& hi) const {
  std::vector<std::size_t> out = wide_;
  if (!(bucketCount(lo, hi) <= static_cast<double>(lanes_.size()))) {
    out.resize(lanes_.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = i;
    }
    return out;
  }
  for (std::int64_t ix = bucketCoord(lo.x()); ix <= bucketCoord(hi.x()); ++ix) {
    for (std::int64_t iy = bucketCoord(lo.y()); iy <= bucketCoord(hi.y()); ++iy) {
      const auto it = buckets_.find(bucketKey(ix, iy));
      if (it != buckets_.end()) {
        out.insert(out.end(), it->second.begin(), it->second.end());
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<LaneId> LaneMap::lanesNear(const Position2d& p, double radius_m) const {
  std::vector<std::pair<double, LaneId>> hits;
  if (!(radius_m >= 0.0)) {
    return {};
  }
  const Position2d r(radius_m, radius_m);
  for (std::size_t i : candidates(p - r, p + r)) {
    const Lane& lane = lanes_[i];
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
