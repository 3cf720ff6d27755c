#pragma once
// CDR (XCDR1 "plain CDR", the ROS 2 rmw serialisation of @final types) by hand. A message starts
// with a 4-byte encapsulation header: 0x00 0x00 = CDR big endian, 0x00 0x01 = CDR little endian,
// then two option bytes. Alignment is relative to the byte after that header: every primitive of
// size n starts at a multiple of n (8 for float64/int64, XCDR1). Strings are a uint32 length that
// counts the terminating NUL, then the bytes and the NUL; sequences a uint32 element count, then
// the elements; fixed arrays only the elements.
//
// CdrReader checks every read against the buffer and throws ParseError naming `what` (the file
// and message) and the byte offset, so a truncated or corrupt message is one clear error, never a
// read past the end.

#include <cstdint>
#include <iterator>
#include <span>
#include <string>
#include <vector>

namespace srq::bag {

class CdrReader {
 public:
  /// Reads the encapsulation header. @throws ParseError naming `what` if it is missing or not
  /// plain CDR (big or little endian).
  CdrReader(std::span<const std::uint8_t> data, std::string what);

  bool bigEndian() const { return big_endian_; }
  /// Bytes left after the current position.
  std::size_t remaining() const { return data_.size() - pos_; }
  /// Current position relative to the start of the buffer (header included).
  std::size_t position() const { return pos_; }

  std::uint8_t u8();
  bool boolean();
  std::int8_t i8() { return static_cast<std::int8_t>(u8()); }
  std::uint16_t u16();
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  std::uint32_t u32();
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::uint64_t u64();
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  float f32();
  double f64();
  std::string string();
  /// A sequence length, checked against the bytes left (each element takes at least
  /// `min_element_bytes`), so a corrupt count cannot make the caller allocate gigabytes.
  std::uint32_t sequenceLength(std::size_t min_element_bytes);
  /// sequence<uint8> / sequence<int8> as raw bytes.
  std::vector<std::uint8_t> byteSequence();
  /// A fixed array float64[out.size()] into `out`.
  void f64Array(std::span<double> out);
  /// Skips `n` raw bytes (no alignment).
  void skip(std::size_t n);

  /// "<what>: byte <pos>: <msg>" as a ParseError.
  [[noreturn]] void fail(const std::string& msg) const;

 private:
  void align(std::size_t n);
  void need(std::size_t n) const;

  std::span<const std::uint8_t> data_;
  std::string what_;
  std::size_t pos_ = 0;
  bool big_endian_ = false;
};

/// Writes little-endian XCDR1 with its encapsulation header (0x00 0x01 0x00 0x00), the format
/// rmw_cyclonedds / rmw_fastrtps produce on x86 and rosbag2 stores.
class CdrWriter {
 public:
  CdrWriter();

  void u8(std::uint8_t v);
  void boolean(bool v) { u8(v ? 1 : 0); }
  void i8(std::int8_t v) { u8(static_cast<std::uint8_t>(v)); }
  void u16(std::uint16_t v);
  void u32(std::uint32_t v);
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void u64(std::uint64_t v);
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f32(float v);
  void f64(double v);
  void string(const std::string& s);
  /// A sequence length (uint32). @throws InvalidArgument above 2^32 - 1 elements.
  void sequenceLength(std::size_t n);
  void byteSequence(std::span<const std::uint8_t> bytes);
  /// A fixed array float64[N]: the elements, no length.
  void f64Array(std::span<const double> v);
  /// sequence<float64>.
  void f64Sequence(std::span<const double> v) {
    sequenceLength(v.size());
    f64Array(v);
  }
  /// A sequence of structs: the length, then `write_element(e)` for each element in order.
  template <typename Range, typename WriteElement>
  void sequence(const Range& elements, WriteElement write_element) {
    sequenceLength(std::size(elements));
    for (const auto& e : elements) {
      write_element(e);
    }
  }

  const std::vector<std::uint8_t>& bytes() const { return out_; }
  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  void align(std::size_t n);
  void raw(const void* p, std::size_t n);

  std::vector<std::uint8_t> out_;
};

}  // namespace srq::bag
