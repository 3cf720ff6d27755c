#pragma once
// PNG encoding without OpenCV: rows SUB-filtered, one zlib stream compressed by libdeflate.
//
// Why not cv::imwrite: it sits in the codecs plugin (srq/mapping/codecs.hpp), whose ~190 libraries
// cost ~0.2 s to load, and its zlib deflate was the largest single cost of `srq process` (a
// 1200 x 1028 heatmap per frame). libdeflate compresses the same rows 2-4x faster; the pixels
// are the same, only the compressed bytes differ.

#include <cstdint>
#include <string>

namespace srq::mapping {

/// Writes `height` rows of `width` pixels, `channels` bytes each (1 grey, 3 RGB, 4 RGBA), rows
/// packed top to bottom, as an 8-bit PNG file.
/// @param level libdeflate compression level 1 (fastest) .. 12 (smallest).
/// @throws InvalidArgument on a bad size, channel count or level; IoError naming `path` when the
///         file cannot be written.
void writePng8(const std::string& path, const std::uint8_t* pixels, int width, int height,
               int channels, int level = 1);

}  // namespace srq::mapping
