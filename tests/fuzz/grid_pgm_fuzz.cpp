// map_server map: "<YAML>\n%%%%\n<image>"; the image is stored as map.pgm next to the YAML (the
// seeds say `image: map.pgm`).
#include "fuzz_utils.hpp"
#include "srq/mapping/grid_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = srq::fuzz::splitParts(srq::fuzz::asView(data, size), 2);
  srq::fuzz::writeFile("map.pgm", parts[1]);
  const std::string yaml = srq::fuzz::writeFile("map.yaml", parts[0]);
  srq::fuzz::expectCleanRejection([&] { (void)srq::mapping::readVisibilityPgm(yaml); });
  return 0;
}
