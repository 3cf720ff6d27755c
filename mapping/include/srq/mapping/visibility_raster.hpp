#pragma once
// The 2D visibility raster: OCCUPIED where the obstacle
// footprint is, VISIBLE where the current scan proves a target would have been seen, OCCLUDED
// elsewhere (shadowed or never observed; unknown is not free).
//
// Two producers (docs/visibility.md):
//  * evidenceVisibility(), the lidar mapping stage: per target height H, a cell is VISIBLE when a
//    beam of the current scan passed through the cell's column below H above the ground before it
//    ended, or ended in the cell below H (on the ground). Obstacles lower than H do not hide a
//    target of height H, and directions without returns give no evidence, so they stay OCCLUDED.
//  * computeVisibility(), 2D line of sight over a footprint, for producers without a point cloud
//    (the simulator's fast sensing). Every footprint cell blocks, whatever its height.
// No PCL/OctoMap here.
//
// Ray casting of computeVisibility (edge rules, pinned by
// tests/mapping/visibility_raster_test.cpp):
//  * Rays start at the sensor position (not the cell centre) and are cast to the centre of every
//    cell on the grid border, so every cell is reached by at least one ray (a 2 x 2 cell ring of
//    rays at the border is denser than the cells).
//  * Each ray visits the cells its segment passes through, in order, by the exact grid traversal
//    of Amanatides & Woo (1987) ("supercover": a ray through a cell corner exactly steps in x
//    first, then y; both cells are visited). The start cell and the end (border) cell are included.
//  * A visited cell whose centre is farther than max_range_m ends the ray (that cell and all behind
//    stay OCCLUDED).
//  * The first obstacle cell a ray visits ends the ray: the obstacle cell itself is OCCUPIED (as
//    are all footprint cells, seen or not) and the cells behind it stay OCCLUDED, unless another
//    ray reaches them unblocked. A cell is VISIBLE iff at least one ray reaches it unblocked.
//  * The sensor's own cell is VISIBLE unless it is an obstacle cell, and never blocks (rays start
//    inside it). A ray never leaves the grid (it ends at its border cell); nothing outside the
//    grid is represented.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/base/grid.hpp"
#include "srq/base/point_cloud.hpp"

namespace srq::mapping {

struct VisibilityOptions : Validatable<VisibilityOptions> {
  /// [m] raster extent along map x / y, centred on the sensor (100 m x 100 m: the 50 m sensor range
  /// each way).
  double size_x_m = 100.0;
  double size_y_m = 100.0;
  /// [m/cell] raster resolution (0.2 m, = the OctoMap resolution).
  double resolution_m = 0.2;
  /// [m] obstacle height band above the local ground (0.3-2.5 m): lower voxels are curbs
  /// and ground noise, higher ones overhangs (trees, signs) a car sees under.
  double height_min_m = 0.3;
  double height_max_m = 2.5;
  /// [m] line-of-sight range limit (= OctoMap max range).
  double max_range_m = 50.0;
  /// [m] target height above the local ground of the pedestrian raster (evidenceVisibility): a
  /// cell is VISIBLE for pedestrians only where a beam passed below this height. Conservative: a
  /// standing child (~1.0 m); an adult is seen wherever a child is.
  double pedestrian_height_m = 1.0;
  /// [m] target height above the local ground of the vehicle raster: a low passenger car's roof
  /// (sports cars ~1.2 m; most cars and vans are taller, hence seen wherever this is).
  double vehicle_height_m = 1.2;
  /// [m] behind the first obstacle return along a beam (a return height_min_m-height_max_m above
  /// its ground, in the beam's azimuth bin or a neighbouring one, at least two cells before the
  /// beam's end), the beam is evidence for a target only where it passes at least this far below
  /// the target's top. Behind an obstacle the ground is not seen but inherited from in front of
  /// it (preprocess), and the beams that get there graze over roofs or pass through car windows:
  /// a beam claimed 3 cm under a child's head behind a parked car proves little. 0.2 m = the
  /// tolerance of the ground estimate (preprocess ground_height_threshold_m). 0 = off.
  double behind_obstacle_margin_m = 0.2;
  /// [m] a beam that passed *below* an obstacle return nearer to the sensor in its azimuth bin
  /// (at least two cells before its end: under or through an object, e.g. a car's windows, the
  /// gap under its body or under a trailer) is no evidence for this distance past that return;
  /// the cell it ends in still is. The cells right behind a parked car are where a pedestrian
  /// steps out from, and the beams that reach them through glass or under the body are few and
  /// refracted or grazing. Beams over an obstacle (a hedge, a car's hood) are not affected.
  /// 5 m: the length of a car plus the 1-4 m behind it. 0 = off.
  double through_obstacle_shadow_m = 5.0;
  /// [points] a scan with fewer returns than this in range (after the ego box) is degenerate
  /// (blocked or failing lidar): every cell but the sensor's own stays OCCLUDED.
  int degenerate_min_points = 1000;
  /// [-] a scan whose returns cover less than this fraction of the azimuth bins
  /// (PreprocessOptions::azimuth_bins) is degenerate too. 0.5 for 360 deg lidars; a sensor with a
  /// narrower field of view needs a lower value.
  double degenerate_min_azimuth_coverage = 0.5;
  /// [m^2] obstacle components (8-connected, after closing) smaller than this are speckle and
  /// removed (Autoware-style noise filter). 0.08 m^2 = 2 cells at 0.2 m; a 0.1 m pole still counts.
  double min_occluder_area_m2 = 0.08;
  /// [cells] radius of the square structuring element of the morphological closing that joins
  /// footprint fragments of one object (sparse far returns); 0 = off.
  int closing_radius_cells = 1;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// Footprint cleaning (noise handling): morphological closing with a (2r+1)^2 square, then removal
/// of 8-connected components smaller than min_occluder_area_m2. In-place on 0/1 cells.
void cleanFootprint(const GridGeometry& geometry, std::vector<std::uint8_t>& footprint,
                    const VisibilityOptions& options);

/// The visibility raster from an obstacle footprint (1 = obstacle, 0 = none; same geometry,
/// row-major). The footprint is used as given (call cleanFootprint() first if it is noisy).
/// @throws InvalidArgument if the footprint size does not match, the sensor lies outside the grid,
///         or !options.IsValid()
VisibilityGrid computeVisibility(const GridGeometry& geometry,
                                 const std::vector<std::uint8_t>& obstacle_footprint,
                                 const Position2d& sensor_xy_m, const VisibilityOptions& options);

/// Visibility from the scan's evidence (see the file comment), one raster per target height.
/// `returns_map` are the scan's returns in the map frame (ground and obstacles, not voxelised:
/// near the sensor a voxel grid would merge beams that each give evidence), ego body removed;
/// returns beyond max_range_m count for the part of their beam within it. Heights above ground come
/// from `ground_elevation` (fallback_ground_z_m where that is empty); the ground under a beam is
/// taken as the lowest of the ground under the sensor, under the return and along the ray between
/// (unknown where the beam passed over something: the lower ground claims less), so the beam's
/// height above it is linear and the part below H is one interval (behind the first obstacle
/// return in its azimuth, below H - behind_obstacle_margin_m; none for
/// through_obstacle_shadow_m past an obstacle it passed under: at most three intervals), marked
/// in a polar grid (azimuth bins of one cell at max_range_m, radial bins of one cell) and read
/// back at the cell centres. An azimuth bin without evidence between two bins with evidence at the
/// same range is filled: the two beams are less than a cell apart at max_range_m, narrower than any
/// target. Footprint cells are OCCUPIED; the sensor's cell is VISIBLE unless it is a footprint
/// cell; cells farther than max_range_m are OCCLUDED. An empty cloud gives only the sensor's cell.
/// @throws InvalidArgument as computeVisibility(), or if a target height is not > 0 or more than
///         8 heights are given
std::vector<VisibilityGrid> evidenceVisibility(
    const GridGeometry& geometry, const std::vector<std::uint8_t>& obstacle_footprint,
    const PointCloud& returns_map, const Position3d& sensor_map, const FloatGrid& ground_elevation,
    double fallback_ground_z_m, const std::vector<double>& target_heights_m,
    const VisibilityOptions& options);

/// evidenceVisibility() in two steps, so the evidence (which needs only the scan and the ground)
/// can be computed while the footprint is still being extracted: evidenceRasters() gives the
/// rasters with the sensor's cell VISIBLE and no footprint; overlayFootprint() then sets every
/// footprint cell OCCUPIED. Together they equal evidenceVisibility() cell for cell.
/// @throws InvalidArgument as evidenceVisibility() (overlayFootprint: a footprint of another size)
std::vector<VisibilityGrid> evidenceRasters(
    const GridGeometry& geometry, const PointCloud& returns_map, const Position3d& sensor_map,
    const FloatGrid& ground_elevation, double fallback_ground_z_m,
    const std::vector<double>& target_heights_m, const VisibilityOptions& options);
void overlayFootprint(const std::vector<std::uint8_t>& obstacle_footprint,
                      std::vector<VisibilityGrid>& rasters);

/// The cells a ray from `from_m` to `to_m` visits, in order (Amanatides & Woo; both end cells
/// included; cells outside the grid are skipped and the walk stops when it leaves the grid).
/// Exposed so tests and tools can check the traversal rules.
std::vector<CellIndex> traverseCells(const GridGeometry& geometry, const Position2d& from_m,
                                     const Position2d& to_m);

}  // namespace srq::mapping
