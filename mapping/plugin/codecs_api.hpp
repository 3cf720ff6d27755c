#pragma once
// The table of functions libsrq_codecs.so exports (srq/mapping/codecs.hpp says why it exists).
// Host and plugin are built together from one tree, so C++ types cross the boundary; exceptions
// do not: each function catches everything and reports it in `error`.

#include <string>
#include <vector>

#include "srq/mapping/codecs.hpp"  // the forward declarations of cv::Mat and pcl::PCLPointCloud2

namespace srq::mapping::codecs {

/// Bumped on every change of this struct; the host refuses a plugin of another version.
inline constexpr int kCodecsApiVersion = 2;

struct CodecsApi {
  int version = kCodecsApiVersion;
  /// cv::imwrite; false with `error` set when OpenCV threw.
  bool (*imwrite)(const std::string& path, const cv::Mat& image, const std::vector<int>& params,
                  bool* written, std::string* error) = nullptr;
  /// cv::imread into `out`; false with `error` set when OpenCV threw.
  bool (*imread)(const std::string& path, int flags, cv::Mat* out, std::string* error) = nullptr;
  /// pcl::PCDReader::read; its result, or -1 with `error` set when PCL threw.
  int (*read_pcd)(const std::string& path, pcl::PCLPointCloud2* blob, std::string* error) = nullptr;
  /// cv::VideoWriter (MJPG in AVI): a handle, or nullptr with `error` set.
  void* (*video_open)(const std::string& path, double fps, int width, int height,
                      std::string* error) = nullptr;
  /// Appends one BGR frame of the opened size; false with `error` set.
  bool (*video_write)(void* handle, const cv::Mat& bgr, std::string* error) = nullptr;
  /// Finishes the file and frees the handle (nullptr: no-op).
  void (*video_close)(void* handle) = nullptr;
};

}  // namespace srq::mapping::codecs

/// The plugin's one exported symbol.
extern "C" const srq::mapping::codecs::CodecsApi* srq_codecs_api();
