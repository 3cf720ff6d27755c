// Closed-loop evaluation scenarios (eval/scenarios/*.yaml).
#include "fuzz_utils.hpp"
#include "srq/eval/scenario.hpp"
#include "srq/services/yaml_section.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(srq::fuzz::asView(data, size));
  srq::fuzz::expectCleanRejection([&] {
    auto root = srq::config::Section::fromString(text, "fuzz.yaml");
    (void)srq::eval::parseScenario(root);
  });
  return 0;
}
