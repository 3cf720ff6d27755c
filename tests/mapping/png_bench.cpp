// PNG encoding of a real heatmap (the bundled sample's preview.png, 1200 x 1028 RGB, the size
// srq process writes per frame): srq's writePng8 (libpng, no filter, zlib level 1) against
// cv::imwrite (libpng too, at OpenCV's default settings: what srq used before, cvtColor to BGR +
// imwrite), same run.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "srq/mapping/png_write.hpp"

namespace {

const cv::Mat& heatmapRgb() {
  static const cv::Mat rgb = [] {
    cv::Mat bgr = cv::imread(SRQ_DATA_DIR "/samples/av2_7fab2350/preview.png", cv::IMREAD_COLOR);
    cv::Mat out;
    cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
    return out;
  }();
  return rgb;
}

std::string outFile() {
  return (std::filesystem::temp_directory_path() /
          ("srq_png_bench_" + std::to_string(getpid()) + ".png"))
      .string();
}

void BM_PngSrqLibpng(benchmark::State& state) {
  const cv::Mat& rgb = heatmapRgb();
  const std::string file = outFile();
  for (auto _ : state) {
    srq::mapping::writePng8(file, rgb.data, rgb.cols, rgb.rows, 3,
                            static_cast<int>(state.range(0)));
  }
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(file));
  std::filesystem::remove(file);
}
BENCHMARK(BM_PngSrqLibpng)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_PngOpenCvImwrite(benchmark::State& state) {
  const cv::Mat& rgb = heatmapRgb();
  const std::string file = outFile();
  for (auto _ : state) {
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite(file, bgr);
  }
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(file));
  std::filesystem::remove(file);
}
BENCHMARK(BM_PngOpenCvImwrite)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
