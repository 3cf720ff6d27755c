#pragma once
// Single-channel float32 TIFF writing without OpenCV (libtiff through cv::imwrite lives in the
// codecs plugin, srq/mapping/codecs.hpp, whose libraries cost ~0.2 s to load). The file is laid out
// as libtiff lays out cv::imwrite's CV_32FC1 TIFF (little endian, uncompressed strips of
// 8 KiB / row bytes rows, image data first, then the directory): byte for byte the same file.

#include <string>

namespace srq::mapping {

/// Writes `height` rows of `width` floats (rows packed top to bottom) as a 32-bit IEEE float,
/// one-sample, uncompressed TIFF.
/// @throws InvalidArgument on a bad size; IoError naming `path` when it cannot be written.
void writeFloatTiff32(const std::string& path, const float* rows, int width, int height);

}  // namespace srq::mapping
