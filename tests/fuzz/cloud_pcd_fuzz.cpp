// PCD clouds (ascii, binary, binary_compressed): srq's header check, then PCL's PCDReader.
#include "fuzz_utils.hpp"
#include "srq/mapping/cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = srq::fuzz::writeFile("cloud.pcd", srq::fuzz::asView(data, size));
  srq::fuzz::expectCleanRejection(
      [&] { (void)srq::mapping::readCloud(path, srq::mapping::CloudFormat::kPcd); });
  return 0;
}
