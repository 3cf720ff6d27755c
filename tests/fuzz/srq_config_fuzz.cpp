// srq.yaml: every module's section reader (mapping, risk, planning) and SrqConfig::IsValid.
#include "fuzz_utils.hpp"
#include "srq/services/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(srq::fuzz::asView(data, size));
  srq::fuzz::expectCleanRejection(
      [&] { (void)srq::services::loadConfigFromString(text, "fuzz.yaml"); });
  return 0;
}
