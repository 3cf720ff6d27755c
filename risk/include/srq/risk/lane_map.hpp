#pragma once
// Lanes as plain values and the map that holds them.

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "srq/base/polyline.hpp"
#include "srq/base/types.hpp"

namespace srq {

/// One lane: a centerline in the direction of travel, a width and its graph links.
struct Lane {
  LaneId id = 0;
  Polyline centerline;             ///< map frame, direction of travel
  double width_m = 3.5;            ///< [m] lane width (bound to bound)
  double speed_limit_mps = 13.89;  ///< [m/s] road speed limit (default 50 km/h)
  std::vector<LaneId> successors;
  std::vector<LaneId> predecessors;
  bool is_intersection = false;  ///< lies inside an intersection (AV2 is_intersection)
};

/// An immutable collection of lanes with lookup by id and by position.
class LaneMap {
 public:
  LaneMap() = default;
  /// Validates and indexes the lanes. Missing predecessor links are filled from successors (and
  /// vice versa), so both directions are always mutual.
  /// @param source names the input in error messages (a file path, or "<memory>").
  /// @throws ValidationError on a duplicate id, width_m <= 0 or not finite, a centerline with
  ///         fewer than 2 points, or a successor/predecessor id that is not in the map.
  explicit LaneMap(std::vector<Lane> lanes, const std::string& source = "<memory>");

  const std::vector<Lane>& lanes() const { return lanes_; }
  std::size_t size() const { return lanes_.size(); }

  /// A 64-bit hash of the lanes' ids, successor links, vertex counts, lengths and end points,
  /// computed once here (the map is immutable): maps that differ in any of these differ in it
  /// (up to hash collisions), so state built on one map is not carried over to another.
  std::uint64_t fingerprint() const { return fingerprint_; }

  /// The lane with this id, or nullptr when there is none.
  const Lane* find(LaneId id) const;
  /// The lane with this id. @throws ValidationError naming the id when there is none.
  const Lane& at(LaneId id) const;

  /// Ids of lanes whose centerline passes within radius_m of p, nearest first (ties by id).
  /// Looks only at the lanes in the spatial index's buckets that the query disc touches, so the
  /// cost follows the lanes near p, not the size of the map.
  std::vector<LaneId> lanesNear(const Position2d& p, double radius_m) const;

  /// [m] side of the spatial index's square buckets (a city block's lanes share a few buckets).
  static constexpr double kIndexCell_m = 25.0;

 private:
  /// Indices into lanes_ of the lanes whose centerline crosses the buckets in [lo, hi] (each
  /// once, ascending); the linear list of all lanes when the box covers more buckets than lanes.
  std::vector<std::size_t> candidates(const Position2d& lo, const Position2d& hi) const;

  std::vector<Lane> lanes_;
  std::unordered_map<LaneId, std::size_t> index_;
  /// Uniform grid over the map: bucket key -> indices of lanes with a centerline segment whose
  /// bounding box overlaps the bucket.
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> buckets_;
  /// Lanes with a segment too long to index bucket by bucket (or too far out for bucket keys):
  /// candidates of every query.
  std::vector<std::size_t> wide_;
  std::uint64_t fingerprint_ = fingerprintOf({});  ///< of lanes_, set last by the constructor

  static std::uint64_t fingerprintOf(const std::vector<Lane>& lanes);
};

}  // namespace srq
