#include "srq/mapping/tiff_write.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "srq/risk/errors.hpp"

namespace srq::mapping {
namespace {

static_assert(std::endian::native == std::endian::little,
              "TIFF writer assumes a little-endian host");

constexpr std::uint16_t kShort = 3;
constexpr std::uint16_t kLong = 4;

struct Entry {
  std::uint16_t tag = 0;
  std::vector<std::uint32_t> values;
};

void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v));
  out.push_back(static_cast<std::uint8_t>(v >> 8U));
}
void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  put16(out, static_cast<std::uint16_t>(v));
  put16(out, static_cast<std::uint16_t>(v >> 16U));
}

/// libtiff's choice (what cv::imwrite's files show): StripOffsets always LONG; StripByteCounts
/// SHORT when there are several and every one fits, LONG for a single strip; the other tags
/// SHORT when the value fits.
std::uint16_t typeOf(const Entry& e) {
  if (e.tag == 273 || (e.tag == 279 && e.values.size() == 1)) {
    return kLong;
  }
  return std::all_of(e.values.begin(), e.values.end(), [](std::uint32_t v) { return v <= 0xFFFFU; })
             ? kShort
             : kLong;
}
std::size_t bytesOf(const Entry& e) { return e.values.size() * (typeOf(e) == kShort ? 2U : 4U); }

void putValues(std::vector<std::uint8_t>& out, const Entry& e) {
  for (const std::uint32_t v : e.values) {
    if (typeOf(e) == kShort) {
      put16(out, static_cast<std::uint16_t>(v));
    } else {
      put32(out, v);
    }
  }
}

}  // namespace

void writeFloatTiff32(const std::string& path, const float* rows, int width, int height) {
  if (width <= 0 || height <= 0 || rows == nullptr || width > 65535 || height > 65535) {
    throw InvalidArgument(path + ": cannot write a float TIFF of " + std::to_string(width) + " x " +
                          std::to_string(height) + " pixels");
  }
  const auto w = static_cast<std::uint32_t>(width);
  const auto h = static_cast<std::uint32_t>(height);
  const std::uint32_t row_bytes = w * 4U;
  // OpenCV's strip height: 8 KiB of rows, at least one, at most the image.
  const std::uint32_t rows_per_strip =
      std::min(h, std::max<std::uint32_t>(1U, (1U << 13U) / row_bytes));
  const std::uint32_t strips = (h + rows_per_strip - 1U) / rows_per_strip;
  const std::uint32_t data_bytes = row_bytes * h;

  Entry offsets{273, {}};
  Entry counts{279, {}};
  for (std::uint32_t s = 0; s < strips; ++s) {
    const std::uint32_t first = s * rows_per_strip;
    offsets.values.push_back(8U + first * row_bytes);
    counts.values.push_back(std::min(rows_per_strip, h - first) * row_bytes);
  }
  std::vector<Entry> entries{{256, {w}}, {257, {h}}, {258, {32}}, {259, {1}},
                             {262, {1}}, offsets,    {277, {1}},  {278, {rows_per_strip}},
                             counts,     {284, {1}}, {339, {3}}};

  // Layout: header, image data, directory, then the arrays too long to sit in their entry (in
  // the order libtiff writes them: StripByteCounts before StripOffsets).
  const std::uint32_t ifd_at = 8U + data_bytes;
  const auto ifd_bytes = static_cast<std::uint32_t>(2U + 12U * entries.size() + 4U);
  std::uint32_t extra_at = ifd_at + ifd_bytes;
  std::vector<std::uint32_t> value_at(entries.size(), 0);
  for (const std::uint16_t tag : {std::uint16_t{279}, std::uint16_t{273}}) {
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].tag == tag && bytesOf(entries[i]) > 4U) {
        value_at[i] = extra_at;
        extra_at += static_cast<std::uint32_t>(bytesOf(entries[i]));
      }
    }
  }

  std::vector<std::uint8_t> head{'I', 'I', 42, 0};
  put32(head, ifd_at);
  std::vector<std::uint8_t> tail;
  put16(tail, static_cast<std::uint16_t>(entries.size()));
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    put16(tail, e.tag);
    put16(tail, typeOf(e));
    put32(tail, static_cast<std::uint32_t>(e.values.size()));
    if (bytesOf(e) > 4U) {
      put32(tail, value_at[i]);
    } else {
      std::vector<std::uint8_t> inline_value;
      putValues(inline_value, e);
      inline_value.resize(4, 0);
      tail.insert(tail.end(), inline_value.begin(), inline_value.end());
    }
  }
  put32(tail, 0);  // no next directory
  for (const std::uint16_t tag : {std::uint16_t{279}, std::uint16_t{273}}) {
    for (const Entry& e : entries) {
      if (e.tag == tag && bytesOf(e) > 4U) {
        putValues(tail, e);
      }
    }
  }

  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    throw IoError(path + ": cannot write TIFF (cannot open the file)");
  }
  bool ok = std::fwrite(head.data(), 1, head.size(), f) == head.size();
  ok = ok &&
       std::fwrite(rows, 4, static_cast<std::size_t>(w) * h, f) == static_cast<std::size_t>(w) * h;
  ok = ok && std::fwrite(tail.data(), 1, tail.size(), f) == tail.size();
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    throw IoError(path + ": cannot write TIFF (write failed: disk full?)");
  }
}

}  // namespace srq::mapping
