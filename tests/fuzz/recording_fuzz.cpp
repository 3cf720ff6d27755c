// Recording manifests with their CSVs: "<recording.yaml>\n%%%%\n<poses.csv>\n%%%%\n<speeds.csv>
// \n%%%%\n<calib.csv>". cloud.bin, cloud.pcd and lanes.yaml exist (manifests only check that).
#include "fuzz_utils.hpp"
#include "srq/services/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool fixtures = [] {
    srq::fuzz::writeFile("cloud.bin", std::string(16, '\0'));
    srq::fuzz::writeFile("cloud.pcd", "");
    srq::fuzz::writeFile("lanes.yaml", "");
    return true;
  }();
  (void)fixtures;
  const auto parts = srq::fuzz::splitParts(srq::fuzz::asView(data, size), 4);
  srq::fuzz::writeFile("poses.csv", parts[1]);
  srq::fuzz::writeFile("speeds.csv", parts[2]);
  srq::fuzz::writeFile("calib.csv", parts[3]);
  const std::string manifest = srq::fuzz::writeFile("recording.yaml", parts[0]);
  srq::fuzz::expectCleanRejection([&] {
    const auto rec = srq::services::loadRecording(manifest);
    for (const auto& f : rec.frames) {
      (void)rec.egoState(f);
      (void)rec.cloudPoseMap(f);
    }
  });
  return 0;
}
