#pragma once
// PNG encoding without OpenCV, with libpng: rows unfiltered, zlib at its fastest level.
//
// Why not cv::imwrite: it sits in the codecs plugin (srq/mapping/codecs.hpp), whose ~190 libraries
// cost ~0.2 s to load, and the heatmap PNG (1200 x 1028 per frame) was the largest single cost of
// `srq process`. cv::imwrite uses the same libpng, but with the Sub filter and zlib's run-length
// strategy, which on heatmaps is slower and writes files ~3x larger (srq_png_bench); the pixels
// are the same, only the compressed bytes differ.

#include <cstdint>
#include <string>

namespace srq::mapping {

/// Writes `height` rows of `width` pixels, `channels` bytes each (1 grey, 3 RGB, 4 RGBA), rows
/// packed top to bottom, as an 8-bit PNG file.
/// @param level zlib compression level 1 (fastest) .. 9 (smallest).
/// @throws InvalidArgument on a bad size, channel count or level; IoError naming `path` when the
///         file cannot be written.
void writePng8(const std::string& path, const std::uint8_t* pixels, int width, int height,
               int channels, int level = 1);

}  // namespace srq::mapping
