#include "srq/mapping/png_write.hpp"

#include <libdeflate.h>

#include <array>
#include <cstdio>
#include <memory>
#include <string_view>
#include <vector>

#include "srq/risk/errors.hpp"

namespace srq::mapping {
namespace {

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 24U));
  out.push_back(static_cast<std::uint8_t>(v >> 16U));
  out.push_back(static_cast<std::uint8_t>(v >> 8U));
  out.push_back(static_cast<std::uint8_t>(v));
}

/// Appends one PNG chunk: length, type, data, CRC-32 of type + data.
void putChunk(std::vector<std::uint8_t>& out, std::string_view type, const std::uint8_t* data,
              std::size_t size) {
  putU32(out, static_cast<std::uint32_t>(size));
  const std::size_t type_at = out.size();
  out.insert(out.end(), type.begin(), type.end());
  out.insert(out.end(), data, data + size);
  putU32(out, libdeflate_crc32(0, out.data() + type_at, size + 4));
}

struct CompressorFree {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

}  // namespace

void writePng8(const std::string& path, const std::uint8_t* pixels, int width, int height,
               int channels, int level) {
  if (width <= 0 || height <= 0 || pixels == nullptr ||
      (channels != 1 && channels != 3 && channels != 4)) {
    throw InvalidArgument(path + ": cannot write a PNG of " + std::to_string(width) + " x " +
                          std::to_string(height) + " pixels with " + std::to_string(channels) +
                          " channels");
  }
  if (level < 1 || level > 12) {
    throw InvalidArgument(path + ": PNG compression level must be 1..12, not " +
                          std::to_string(level));
  }
  const auto row_bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  const auto rows = static_cast<std::size_t>(height);
  const auto bpp = static_cast<std::size_t>(channels);

  // Filter type 1 (Sub) on every row: each byte minus the same channel of the pixel to its
  // left. Flat areas (most of a heatmap) become zeros, which deflate shrinks well and fast.
  std::vector<std::uint8_t> filtered(rows * (row_bytes + 1));
  for (std::size_t y = 0; y < rows; ++y) {
    const std::uint8_t* src = pixels + y * row_bytes;
    std::uint8_t* dst = filtered.data() + y * (row_bytes + 1);
    dst[0] = 1;
    for (std::size_t i = 0; i < bpp; ++i) {
      dst[1 + i] = src[i];
    }
    for (std::size_t i = bpp; i < row_bytes; ++i) {
      dst[1 + i] = static_cast<std::uint8_t>(src[i] - src[i - bpp]);
    }
  }

  const std::unique_ptr<libdeflate_compressor, CompressorFree> compressor(
      libdeflate_alloc_compressor(level));
  if (!compressor) {
    throw IoError(path + ": cannot allocate a PNG compressor");
  }
  std::vector<std::uint8_t> idat(libdeflate_zlib_compress_bound(compressor.get(), filtered.size()));
  const std::size_t idat_size = libdeflate_zlib_compress(compressor.get(), filtered.data(),
                                                         filtered.size(), idat.data(), idat.size());
  if (idat_size == 0) {
    throw IoError(path + ": PNG compression failed");
  }

  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  png.reserve(idat_size + 64);
  std::vector<std::uint8_t> ihdr;
  putU32(ihdr, static_cast<std::uint32_t>(width));
  putU32(ihdr, static_cast<std::uint32_t>(height));
  const std::uint8_t colour_type = channels == 1 ? 0 : channels == 3 ? 2 : 6;
  // Bit depth 8, colour type, compression 0 (deflate), filter method 0, no interlace.
  ihdr.insert(ihdr.end(), {8, colour_type, 0, 0, 0});
  putChunk(png, "IHDR", ihdr.data(), ihdr.size());
  putChunk(png, "IDAT", idat.data(), idat_size);
  putChunk(png, "IEND", nullptr, 0);

  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    throw IoError(path + ": cannot write PNG (cannot open the file)");
  }
  const bool written = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    throw IoError(path + ": cannot write PNG (write failed: disk full?)");
  }
}

}  // namespace srq::mapping
