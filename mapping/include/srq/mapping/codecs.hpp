#pragma once
// Image and PCD file codecs, loaded on first use from srq's codecs plugin (libsrq_codecs.so).
//
// Why a plugin: OpenCV's imgcodecs pulls in GDAL and PCL's io pulls in VTK and OpenNI, ~190
// shared libraries that every srq process would map at start-up (about 0.2 s before main()),
// although most runs read no PCD file. The plugin holds the only calls into those two libraries;
// every srq binary stays free of them and dlopen()s the plugin the first time it reads a PCD file
// or a map_server image, writes a video (--video), or srq-eval writes a plot. (Heatmap / visibility
// PNGs and risk.tiff are written without it: png_write.hpp, tiff_write.hpp.)
//
// Where it is looked for, first found wins: $SRQ_CODECS_PLUGIN (a file path); beside the running
// executable's installed libraries (<exe>/../<libdir>/srq/libsrq_codecs.so); the build tree; the
// configured install prefix. A missing or broken plugin is an IoError naming every place looked
// at, raised by the call that needed it (the file it was for fails, nothing crashes).
//
// No OpenCV or PCL header is included here: callers that pass cv::Mat or pcl::PCLPointCloud2
// include those headers themselves.

#include <string>
#include <vector>

namespace cv {
class Mat;
}
namespace pcl {
struct PCLPointCloud2;
}

namespace srq::mapping::codecs {

/// cv::imwrite through the plugin. @returns cv::imwrite's result.
/// @throws IoError when the plugin cannot be loaded or OpenCV throws (text names `path`).
bool imwrite(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {});

/// cv::imread through the plugin: an empty `out` when the file is not a readable image.
/// @throws IoError when the plugin cannot be loaded or OpenCV throws (text names `path`).
void imread(const std::string& path, int flags, cv::Mat& out);

/// pcl::PCDReader::read through the plugin. @returns its result (< 0: unreadable); `error` gets
/// the text of an exception PCL threw (then the result is -1).
/// @throws IoError when the plugin cannot be loaded.
int readPcd(const std::string& path, pcl::PCLPointCloud2& blob, std::string& error);

/// An MJPG AVI video written frame by frame (cv::VideoWriter through the plugin).
class VideoWriter {
 public:
  /// @throws IoError naming `path` when the plugin is missing or the file cannot be opened.
  VideoWriter(const std::string& path, double fps, int width, int height);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  VideoWriter(VideoWriter&&) = delete;
  VideoWriter& operator=(VideoWriter&&) = delete;
  /// Appends a BGR 8-bit frame of the opened size. @throws IoError naming the file.
  void write(const cv::Mat& bgr);
  /// Finishes the file (also done by the destructor).
  void close();

 private:
  std::string path_;
  void* handle_ = nullptr;
};

/// Path of the loaded plugin (loads it). @throws IoError as above.
std::string pluginPath();

}  // namespace srq::mapping::codecs
