#include "srq/mapping/tiff_write.hpp"

#include <tiffio.h>

#include <algorithm>
#include <array>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"

namespace srq::mapping {
namespace {

/// libtiff's first error message for this file, instead of its default print to stderr.
int keepTiffError(TIFF* /*tif*/, void* user_data, const char* module, const char* format,
                  va_list args) {
  auto* message = static_cast<std::string*>(user_data);
  if (message->empty()) {
    std::array<char, 256> text{};
    std::vsnprintf(text.data(), text.size(), format, args);
    *message = (module != nullptr ? std::string(module) + ": " : std::string()) + text.data();
  }
  return 1;  // handled: not also printed by the global handler
}

int ignoreTiffWarning(TIFF* /*tif*/, void* /*user_data*/, const char* /*module*/,
                      const char* /*format*/, va_list /*args*/) {
  return 1;
}

struct OptionsFree {
  void operator()(TIFFOpenOptions* o) const { TIFFOpenOptionsFree(o); }
};

}  // namespace

void writeFloatTiff32(const std::string& path, const float* rows, int width, int height) {
  if (width <= 0 || height <= 0 || rows == nullptr) {
    throw InvalidArgument(path + ": cannot write a float TIFF of " + std::to_string(width) + " x " +
                          std::to_string(height) + " pixels");
  }
  std::string error;
  const std::unique_ptr<TIFFOpenOptions, OptionsFree> options(TIFFOpenOptionsAlloc());
  if (!options) {
    throw IoError(path + ": cannot write TIFF (out of memory)");
  }
  TIFFOpenOptionsSetErrorHandlerExtR(options.get(), keepTiffError, &error);
  TIFFOpenOptionsSetWarningHandlerExtR(options.get(), ignoreTiffWarning, nullptr);
  TIFF* tif = TIFFOpenExt(path.c_str(), "w", options.get());
  if (tif == nullptr) {
    throw IoError(path + ": cannot write TIFF (" +
                  (error.empty() ? "cannot open the file" : error) + ")");
  }
  const auto w = static_cast<std::uint32_t>(width);
  const auto h = static_cast<std::uint32_t>(height);
  // The tags and strip height cv::imwrite gives a CV_32FC1 image (uncompressed strips of
  // 8 KiB / row bytes rows, at least one row, at most the image), so risk.tiff is the file
  // cv::imwrite writes, byte for byte.
  const auto rows_per_strip = static_cast<std::uint32_t>(
      std::min<std::uint64_t>(h, std::max<std::uint64_t>(1U, 8192U / (std::uint64_t{w} * 4U))));
  bool ok = TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, w) != 0 &&
            TIFFSetField(tif, TIFFTAG_IMAGELENGTH, h) != 0 &&
            TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 32) != 0 &&
            TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE) != 0 &&
            TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK) != 0 &&
            TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) != 0 &&
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rows_per_strip) != 0 &&
            TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_IEEEFP) != 0 &&
            TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1) != 0;
  // TIFFWriteScanline takes a mutable row (codecs may encode in place): hand it a copy.
  std::vector<float> row(w);
  for (std::uint32_t y = 0; ok && y < h; ++y) {
    std::copy_n(rows + static_cast<std::size_t>(y) * w, w, row.begin());
    ok = TIFFWriteScanline(tif, row.data(), y, 0) == 1;
  }
  ok = ok && TIFFFlush(tif) != 0;
  TIFFClose(tif);
  if (!ok) {
    throw IoError(path + ": cannot write TIFF (" +
                  (error.empty() ? "write failed: disk full?" : error) + ")");
  }
}

}  // namespace srq::mapping
