#include "srq/mapping/opencv_logging.hpp"

#include <cstdlib>
#include <opencv2/core/utils/logger.hpp>

namespace srq::mapping {

bool quietOpenCvLogging() {
  static const bool kSet = [] {
    if (std::getenv("OPENCV_LOG_LEVEL") == nullptr) {
      cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    }
    return true;
  }();
  return kSet;
}

}  // namespace srq::mapping
