// srq's YAML lane schema (risk/lane_io.hpp).
#include "fuzz_utils.hpp"
#include "srq/risk/lane_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = srq::fuzz::writeFile("lanes.yaml", srq::fuzz::asView(data, size));
  srq::fuzz::expectCleanRejection([&] { (void)srq::loadLaneMapYaml(path); });
  return 0;
}
