// KITTI (4 x float32) and kitti5 (5 x float32) .bin clouds. The first byte picks the layout.
#include "fuzz_utils.hpp"
#include "srq/mapping/cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  const auto format =
      (data[0] & 1U) != 0 ? srq::mapping::CloudFormat::kKitti5 : srq::mapping::CloudFormat::kKitti;
  const std::string path = srq::fuzz::writeFile("cloud.bin", srq::fuzz::asView(data + 1, size - 1));
  srq::fuzz::expectCleanRejection([&] { (void)srq::mapping::readCloud(path, format); });
  return 0;
}
