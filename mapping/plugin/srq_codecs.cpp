// libsrq_codecs.so: the only code of srq that calls OpenCV's imgcodecs and PCL's io (see
// srq/mapping/codecs.hpp).
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <exception>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "codecs_api.hpp"

namespace {

using srq::mapping::codecs::CodecsApi;

bool imwriteImpl(const std::string& path, const cv::Mat& image, const std::vector<int>& params,
                 bool* written, std::string* error) {
  try {
    *written = cv::imwrite(path, image, params);
    return true;
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown exception";
  }
  return false;
}

bool imreadImpl(const std::string& path, int flags, cv::Mat* out, std::string* error) {
  try {
    *out = cv::imread(path, flags);
    return true;
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown exception";
  }
  return false;
}

int readPcdImpl(const std::string& path, pcl::PCLPointCloud2* blob, std::string* error) {
  try {
    pcl::PCDReader reader;
    return reader.read(path, *blob);
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown exception";
  }
  return -1;
}

void* videoOpenImpl(const std::string& path, double fps, int width, int height,
                    std::string* error) {
  try {
    auto w = std::make_unique<cv::VideoWriter>();
    // CAP_OPENCV_MJPEG: OpenCV's own MJPG-in-AVI writer, no FFmpeg or GStreamer involved.
    if (!w->open(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                 cv::Size(width, height), true)) {
      *error = "OpenCV cannot open an MJPG AVI writer";
      return nullptr;
    }
    return w.release();
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown exception";
  }
  return nullptr;
}

bool videoWriteImpl(void* handle, const cv::Mat& bgr, std::string* error) {
  try {
    static_cast<cv::VideoWriter*>(handle)->write(bgr);
    return true;
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown exception";
  }
  return false;
}

void videoCloseImpl(void* handle) {
  try {
    delete static_cast<cv::VideoWriter*>(handle);  // NOLINT(cppcoreguidelines-owning-memory)
  } catch (...) {  // NOLINT(bugprone-empty-catch): nothing to report to at close
  }
}

const CodecsApi kApi{srq::mapping::codecs::kCodecsApiVersion,
                     &imwriteImpl,
                     &imreadImpl,
                     &readPcdImpl,
                     &videoOpenImpl,
                     &videoWriteImpl,
                     &videoCloseImpl};

}  // namespace

extern "C" __attribute__((visibility("default"))) const CodecsApi* srq_codecs_api() {
  return &kApi;
}
