#pragma once
// Reading lidar clouds from files: KITTI-layout .bin (float32 x, y, z, intensity), a 5-float
// variant (nuScenes: x, y, z, intensity, ring) and PCD (ascii, binary, binary_compressed via PCL).

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "srq/base/point_cloud.hpp"

namespace srq::mapping {

enum class CloudFormat {
  kKitti,   ///< .bin, 4 x float32 per point (x, y, z, intensity), little endian
  kKitti5,  ///< .bin, 5 x float32 per point (x, y, z, intensity, ring/extra); the 5th is ignored
  kPcd,     ///< Point Cloud Data file (needs fields x, y, z; intensity optional)
};

/// "kitti" | "kitti5" | "pcd" -> format; nullopt for anything else.
std::optional<CloudFormat> cloudFormatFromName(std::string_view name);
/// The canonical name of a format ("kitti", "kitti5", "pcd").
std::string_view cloudFormatName(CloudFormat format);

/// What a read did with the records of a file.
struct CloudReadStats {
  std::size_t points_read = 0;               ///< records in the file
  std::size_t points_dropped_nonfinite = 0;  ///< records with a NaN/Inf coordinate (dropped)
};

/// Reads a cloud; points with a non-finite coordinate are dropped and counted.
/// @throws IoError if the file cannot be opened
/// @throws ParseError naming the file if a .bin size is not a multiple of the record size, or the
///         file is not a readable PCD (bad header, missing x/y/z fields, truncated data)
/// @throws ValidationError naming the file if it holds no finite point (including an empty file)
PointCloud readCloud(const std::string& path, CloudFormat format, CloudReadStats* stats = nullptr);

/// Writes a KITTI-layout .bin (4 floats per point; intensity 0 when absent). Tests and tools.
/// @throws IoError if the file cannot be written
void writeKittiBin(const PointCloud& cloud, const std::string& path);

}  // namespace srq::mapping
