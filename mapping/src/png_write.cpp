#include "srq/mapping/png_write.hpp"

#include <png.h>

#include <array>
#include <csetjmp>
#include <cstdio>
#include <string>

#include "srq/base/errors.hpp"

namespace srq::mapping {
namespace {

/// libpng's error message, kept for the exception thrown once libpng has unwound (libpng is C:
/// an exception must not cross it, so errors leave it by longjmp to encodePng).
struct PngFailure {
  std::array<char, 200> message{};
};

[[noreturn]] void onPngError(png_structp png, png_const_charp message) {
  auto* failure = static_cast<PngFailure*>(png_get_error_ptr(png));
  std::snprintf(failure->message.data(), failure->message.size(), "%s", message);
  png_longjmp(png, 1);
}

void onPngWarning(png_structp /*png*/, png_const_charp /*message*/) {}

/// Encodes the rows into `file`; false with `failure` filled in on a libpng error. Nothing with
/// a destructor lives in this frame, so libpng's longjmp back to the setjmp below skips nothing.
bool encodePng(std::FILE* file, const std::uint8_t* pixels, png_uint_32 width, png_uint_32 height,
               int colour_type, std::size_t row_bytes, int level, PngFailure* failure) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, failure, onPngError, onPngWarning);
  if (png == nullptr) {
    std::snprintf(failure->message.data(), failure->message.size(), "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(failure->message.data(), failure->message.size(), "out of memory");
    return false;
  }
  // libpng's documented error path: onPngError longjmps back here.
  if (setjmp(png_jmpbuf(png)) != 0) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, 8, colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // No row filter: a heatmap is flat areas of a few colours, which zlib's fastest level already
  // matches as repeated pixels. On the sample's heatmap this beat Sub (cv::imwrite's choice) by
  // ~10 % in time and in size, and libpng's adaptive choice among all five filters by ~35 % in
  // time (srq_png_bench and the measurements quoted in README.md).
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_set_compression_level(png, level);
  png_write_info(png, info);
  for (png_uint_32 y = 0; y < height; ++y) {
    png_write_row(png, pixels + y * row_bytes);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void writePng8(const std::string& path, const std::uint8_t* pixels, int width, int height,
               int channels, int level) {
  if (width <= 0 || height <= 0 || pixels == nullptr ||
      (channels != 1 && channels != 3 && channels != 4)) {
    throw InvalidArgument(path + ": cannot write a PNG of " + std::to_string(width) + " x " +
                          std::to_string(height) + " pixels with " + std::to_string(channels) +
                          " channels");
  }
  if (level < 1 || level > 9) {
    throw InvalidArgument(path + ": PNG compression level must be 1..9, not " +
                          std::to_string(level));
  }
  const int colour_type = channels == 1   ? PNG_COLOR_TYPE_GRAY
                          : channels == 3 ? PNG_COLOR_TYPE_RGB
                                          : PNG_COLOR_TYPE_RGB_ALPHA;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    throw IoError(path + ": cannot write PNG (cannot open the file)");
  }
  PngFailure failure;
  const bool encoded =
      encodePng(file, pixels, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                colour_type, static_cast<std::size_t>(width) * channels, level, &failure);
  const bool closed = std::fclose(file) == 0;
  if (!encoded) {
    throw IoError(path + ": cannot write PNG (libpng: " + failure.message.data() + ")");
  }
  if (!closed) {
    throw IoError(path + ": cannot write PNG (write failed: disk full?)");
  }
}

}  // namespace srq::mapping
