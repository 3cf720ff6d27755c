#pragma once
// The 2D visibility raster (DESIGN data flow: VisibilityRaster): OCCUPIED where the obstacle
// footprint is, VISIBLE where the current sensor origin has line of sight within range, OCCLUDED
// elsewhere (shadowed or never observed; unknown is not free, STYLE 9).
//
// The core, computeVisibility(), needs only a 2D obstacle footprint, so a simulator without any
// point cloud can use it. No PCL/OctoMap here.
//
// Ray casting (edge rules, pinned by tests/mapping/visibility_raster_test.cpp):
//  * Rays start at the sensor position (not the cell centre) and are cast to the centre of every
//    cell on the grid border, so every cell is reached by at least one ray (a 2 x 2 cell ring of
//    rays at the border is denser than the cells).
//  * Each ray visits the cells its segment passes through, in order, by the exact grid traversal
//    of Amanatides & Woo (1987) ("supercover": a ray through a cell corner exactly steps in x
//    first, then y; both cells are visited). The start cell and the end (border) cell are included.
//  * A visited cell whose centre is farther than the ray's range limit ends the ray (that cell and
//    all behind stay OCCLUDED). The range limit of a ray is max_range_m, or
//    no_return_visible_range_m in azimuths without any lidar return (see below).
//  * The first obstacle cell a ray visits ends the ray: the obstacle cell itself is OCCUPIED (as
//    are all footprint cells, seen or not) and the cells behind it stay OCCLUDED, unless another
//    ray reaches them unblocked. A cell is VISIBLE iff at least one ray reaches it unblocked.
//  * The sensor's own cell is VISIBLE unless it is an obstacle cell, and never blocks (rays start
//    inside it). A ray never leaves the grid (it ends at its border cell); nothing outside the
//    grid is represented.

#include <cstdint>
#include <string>
#include <vector>

#include "srq/risk/grid.hpp"

namespace srq::mapping {

struct VisibilityOptions {
  /// [m] raster extent along map x / y, centred on the sensor (issue: 100 m x 100 m).
  double size_x_m = 100.0;
  double size_y_m = 100.0;
  /// [m/cell] raster resolution (issue: 0.2 m, = OctoMap resolution).
  double resolution_m = 0.2;
  /// [m] obstacle height band above the local ground (issue: 0.3-2.5 m): lower voxels are curbs
  /// and ground noise, higher ones overhangs (trees, signs) a car sees under.
  double height_min_m = 0.3;
  double height_max_m = 2.5;
  /// [m] line-of-sight range limit (= OctoMap max range).
  double max_range_m = 50.0;
  /// [m] range limit in azimuths where the lidar returned nothing at all (sky, absorbing
  /// surfaces): visible only this far, not to infinity (issue). ~ the distance at which an HDL-64's
  /// lowest beams reach the road.
  double no_return_visible_range_m = 20.0;
  /// [m^2] obstacle components (8-connected, after closing) smaller than this are speckle and
  /// removed (Autoware-style noise filter). 0.08 m^2 = 2 cells at 0.2 m; a 0.1 m pole still counts.
  double min_occluder_area_m2 = 0.08;
  /// [cells] radius of the square structuring element of the morphological closing that joins
  /// footprint fragments of one object (sparse far returns); 0 = off.
  int closing_radius_cells = 1;

  bool IsValid(std::string* why) const;
};

/// Per-azimuth observation of the current scan: the farthest return's horizontal range [m] in each
/// of n equal bins of the map-frame azimuth (bin k covers [-pi + k*2pi/n, -pi + (k+1)*2pi/n)
/// around the sensor); <= 0 means no return in that bin. Empty = every azimuth had a return.
using AzimuthRanges = std::vector<float>;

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
                                 const Position2d& sensor_xy_m, const VisibilityOptions& options,
                                 const AzimuthRanges& azimuth_max_range_m = {});

/// The cells a ray from `from_m` to `to_m` visits, in order (Amanatides & Woo; both end cells
/// included; cells outside the grid are skipped and the walk stops when it leaves the grid).
/// Exposed so tests and tools can check the traversal rules.
std::vector<CellIndex> traverseCells(const GridGeometry& geometry, const Position2d& from_m,
                                     const Position2d& to_m);

}  // namespace srq::mapping
