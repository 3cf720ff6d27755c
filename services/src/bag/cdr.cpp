#include "srq/services/bag/cdr.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <limits>

#include "srq/base/errors.hpp"

namespace srq::bag {
namespace {

constexpr std::size_t kHeaderBytes = 4;

template <typename T>
T byteSwap(T v) {
  std::array<std::uint8_t, sizeof(T)> b{};
  std::memcpy(b.data(), &v, sizeof(T));
  std::reverse(b.begin(), b.end());
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

}  // namespace

CdrReader::CdrReader(std::span<const std::uint8_t> data, std::string what)
    : data_(data), what_(std::move(what)) {
  if (data_.size() < kHeaderBytes) {
    fail("message of " + std::to_string(data_.size()) +
         " bytes has no CDR encapsulation header (4 bytes)");
  }
  if (data_[0] != 0 || data_[1] > 1) {
    fail("encapsulation 0x" + std::to_string(data_[0]) + "/" + std::to_string(data_[1]) +
         " is not plain CDR (0x00 0x00 big endian, 0x00 0x01 little endian)");
  }
  big_endian_ = data_[1] == 0;
  pos_ = kHeaderBytes;
}

void CdrReader::fail(const std::string& msg) const {
  throw ParseError(what_ + ": byte " + std::to_string(pos_) + ": " + msg);
}

void CdrReader::need(std::size_t n) const {
  if (n > data_.size() - pos_) {
    fail("truncated: needs " + std::to_string(n) + " more bytes, " +
         std::to_string(data_.size() - pos_) + " left");
  }
}

void CdrReader::align(std::size_t n) {
  const std::size_t rel = pos_ - kHeaderBytes;
  const std::size_t pad = (n - rel % n) % n;
  need(pad);
  pos_ += pad;
}

namespace {
template <typename T>
T readPrimitive(std::span<const std::uint8_t> data, std::size_t pos, bool big_endian) {
  T v;
  std::memcpy(&v, data.data() + pos, sizeof(T));
  const bool host_big = std::endian::native == std::endian::big;
  return big_endian == host_big ? v : byteSwap(v);
}
}  // namespace

std::uint8_t CdrReader::u8() {
  need(1);
  return data_[pos_++];
}

bool CdrReader::boolean() {
  const std::uint8_t v = u8();
  if (v > 1) {
    --pos_;
    fail("boolean byte " + std::to_string(v) + " is neither 0 nor 1");
  }
  return v == 1;
}

// NOLINTBEGIN(cppcoreguidelines-macro-usage): six identical primitive readers
#define SRQ_CDR_READ(name, type)                                  \
  type CdrReader::name() {                                        \
    align(sizeof(type));                                          \
    need(sizeof(type));                                           \
    const auto v = readPrimitive<type>(data_, pos_, big_endian_); \
    pos_ += sizeof(type);                                         \
    return v;                                                     \
  }
SRQ_CDR_READ(u16, std::uint16_t)
SRQ_CDR_READ(u32, std::uint32_t)
SRQ_CDR_READ(u64, std::uint64_t)
SRQ_CDR_READ(f32, float)
SRQ_CDR_READ(f64, double)
// NOLINTEND(cppcoreguidelines-macro-usage)
#undef SRQ_CDR_READ

std::string CdrReader::string() {
  const std::uint32_t n = u32();
  if (n == 0) {
    // Not valid CDR (the NUL is counted) but some writers emit it for "".
    return {};
  }
  need(n);
  if (data_[pos_ + n - 1] != 0) {
    fail("string of length " + std::to_string(n) + " is not NUL-terminated");
  }
  std::string s(reinterpret_cast<const char*>(data_.data() + pos_), n - 1);
  pos_ += n;
  return s;
}

std::uint32_t CdrReader::sequenceLength(std::size_t min_element_bytes) {
  const std::uint32_t n = u32();
  if (min_element_bytes > 0 && static_cast<std::uint64_t>(n) * min_element_bytes > remaining()) {
    pos_ -= 4;
    fail("sequence of " + std::to_string(n) + " elements does not fit in the " +
         std::to_string(remaining() - 4) + " bytes left");
  }
  return n;
}

std::vector<std::uint8_t> CdrReader::byteSequence() {
  const std::uint32_t n = sequenceLength(1);
  std::vector<std::uint8_t> out(data_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                data_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
  pos_ += n;
  return out;
}
void CdrReader::f64Array(std::span<double> out) {
  for (double& x : out) {
    x = f64();
  }
}

void CdrReader::skip(std::size_t n) {
  need(n);
  pos_ += n;
}

// ---- writer ---------------------------------------------------------------------------------

CdrWriter::CdrWriter() { out_ = {0x00, 0x01, 0x00, 0x00}; }

void CdrWriter::align(std::size_t n) {
  const std::size_t rel = out_.size() - kHeaderBytes;
  out_.resize(out_.size() + (n - rel % n) % n, 0);
}

void CdrWriter::raw(const void* p, std::size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  out_.insert(out_.end(), b, b + n);
}

namespace {
template <typename T>
T toLittle(T v) {
  return std::endian::native == std::endian::little ? v : byteSwap(v);
}
}  // namespace

void CdrWriter::u8(std::uint8_t v) { out_.push_back(v); }
void CdrWriter::u16(std::uint16_t v) {
  align(2);
  v = toLittle(v);
  raw(&v, 2);
}
void CdrWriter::u32(std::uint32_t v) {
  align(4);
  v = toLittle(v);
  raw(&v, 4);
}
void CdrWriter::u64(std::uint64_t v) {
  align(8);
  v = toLittle(v);
  raw(&v, 8);
}
void CdrWriter::f32(float v) {
  align(4);
  v = toLittle(v);
  raw(&v, 4);
}
void CdrWriter::f64(double v) {
  align(8);
  v = toLittle(v);
  raw(&v, 8);
}
void CdrWriter::string(const std::string& s) {
  sequenceLength(s.size() + 1);
  raw(s.data(), s.size());
  out_.push_back(0);
}
void CdrWriter::sequenceLength(std::size_t n) {
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("CDR sequence of " + std::to_string(n) + " elements exceeds 2^32 - 1");
  }
  u32(static_cast<std::uint32_t>(n));
}
void CdrWriter::byteSequence(std::span<const std::uint8_t> bytes) {
  sequenceLength(bytes.size());
  raw(bytes.data(), bytes.size());
}
void CdrWriter::f64Array(std::span<const double> v) {
  for (const double x : v) {
    f64(x);
  }
}

}  // namespace srq::bag
