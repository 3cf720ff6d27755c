// DDS service config: "<service.yaml>\n%%%%\n<srq.yaml>"; service.yaml may name srq.yaml as
// srq_config and lanes.yaml (exists) as an inline scene's lane map.
#include "fuzz_utils.hpp"
#include "srq/services/config_dds.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool fixtures = [] {
    srq::fuzz::writeFile("lanes.yaml", "");
    return true;
  }();
  (void)fixtures;
  const auto parts = srq::fuzz::splitParts(srq::fuzz::asView(data, size), 2);
  srq::fuzz::writeFile("srq.yaml", parts[1]);
  const std::string path = srq::fuzz::writeFile("service.yaml", parts[0]);
  srq::fuzz::expectCleanRejection([&] { (void)srq::services::loadServiceConfig(path); });
  return 0;
}
