#pragma once
// Exports of the visibility raster: ROS map_server trinary PGM + YAML, a colour
// PNG, and the nav_msgs/OccupancyGrid int8 layout for DDS.

#include <cstdint>
#include <string>
#include <vector>

#include "srq/base/grid.hpp"

namespace srq::mapping {

/// Trinary pixel values (map_server, negate 0).
inline constexpr std::uint8_t kPgmOccupied = 0;
inline constexpr std::uint8_t kPgmOccluded = 205;
inline constexpr std::uint8_t kPgmVisible = 254;

/// Writes a binary PGM (P5) and its map_server YAML: image (the PGM's file name, relative to the
/// YAML), resolution, origin [x, y, 0] of the lower-left pixel, negate 0, occupied_thresh 0.65,
/// free_thresh 0.196, mode trinary. The image's top row is the largest y (rows flipped).
/// @throws IoError naming the file that cannot be written
void writeVisibilityPgm(const VisibilityGrid& grid, const std::string& pgm_path,
                        const std::string& yaml_path);

/// Reads a map_server YAML + its PGM (trinary values; with mode trinary and negate 0 a pixel p is
/// occupied if (255-p)/255 > occupied_thresh, free if < free_thresh, else occluded).
/// @throws IoError if a file cannot be opened
/// @throws ParseError naming the file if the YAML or the image cannot be parsed
/// @throws ValidationError naming the file and key for a missing/invalid key (resolution <= 0,
///         negate not 0/1, origin not 3 numbers, ...)
VisibilityGrid readVisibilityPgm(const std::string& yaml_path);

/// nav_msgs/OccupancyGrid data: -1 occluded/unknown, 0 visible, 100 occupied; row-major, row 0 =
/// smallest y (no flip).
std::vector<std::int8_t> toOccupancyGridData(const VisibilityGrid& grid);
/// Inverse of toOccupancyGridData, with map_server's thresholds for other producers: negative
/// occluded, [0, 19] visible (< free_thresh 0.196), [20, 64] occluded (unknown), [65, 100]
/// occupied.
/// @throws InvalidArgument if data.size() != geometry.cellCount() or a value exceeds 100
VisibilityGrid fromOccupancyGridData(const GridGeometry& geometry,
                                     const std::vector<std::int8_t>& data);

}  // namespace srq::mapping
