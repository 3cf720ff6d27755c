// Argoverse 2 map JSON (risk/lane_io.hpp); the first byte toggles drop_dangling_links.
#include "fuzz_utils.hpp"
#include "srq/risk/lane_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  srq::Av2Options options;
  options.drop_dangling_links = (data[0] & 1U) == 0;
  const std::string path = srq::fuzz::writeFile("map.json", srq::fuzz::asView(data + 1, size - 1));
  srq::fuzz::expectCleanRejection([&] { (void)srq::loadAv2MapJson(path, options); });
  return 0;
}
