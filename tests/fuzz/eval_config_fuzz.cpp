// The evaluation config (eval/config/eval.yaml).
#include "fuzz_utils.hpp"
#include "srq/eval/eval_config.hpp"
#include "srq/services/yaml_section.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(srq::fuzz::asView(data, size));
  srq::fuzz::expectCleanRejection([&] {
    auto root = srq::config::Section::fromString(text, "fuzz.yaml");
    (void)srq::eval::readEvalConfig(root);
  });
  return 0;
}
