// Pose CSVs (services/recording.hpp), then pose interpolation across the read span.
#include "fuzz_utils.hpp"
#include "srq/services/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = srq::fuzz::writeFile("poses.csv", srq::fuzz::asView(data, size));
  srq::fuzz::expectCleanRejection([&] {
    const auto poses = srq::services::readPoseCsv(path);
    const double t0 = poses.front().stamp_s;
    const double t1 = poses.back().stamp_s;
    for (const double u : {-0.5, 0.0, 0.25, 0.5, 1.0, 1.5}) {
      (void)srq::services::interpolatePose(poses, t0 + u * (t1 - t0), 0.01, "fuzz");
    }
  });
  return 0;
}
