#pragma once
// Single-channel float32 TIFF writing without OpenCV's imgcodecs (cv::imwrite lives in the codecs
// plugin, srq/mapping/codecs.hpp, whose libraries cost ~0.2 s to load), with libtiff itself and
// the tags and strip height cv::imwrite sets for a CV_32FC1 image (uncompressed strips of
// 8 KiB / row bytes rows): byte for byte the file cv::imwrite writes.

#include <string>

namespace srq::mapping {

/// Writes `height` rows of `width` floats (rows packed top to bottom) as a 32-bit IEEE float,
/// one-sample, uncompressed TIFF.
/// @throws InvalidArgument on a bad size; IoError naming `path` when it cannot be written.
void writeFloatTiff32(const std::string& path, const float* rows, int width, int height);

}  // namespace srq::mapping
