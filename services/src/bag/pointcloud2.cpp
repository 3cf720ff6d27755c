#include "srq/services/bag/pointcloud2.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <optional>

#include "srq/base/errors.hpp"

namespace srq::bag {
namespace {

struct Slot {
  std::uint32_t offset = 0;
  std::uint8_t type = 0;
};

/// One element of `type` at p in the given byte order, as double.
double readElement(const std::uint8_t* p, std::uint8_t type, bool big_endian) {
  std::array<std::uint8_t, 8> b{};
  const std::size_t n = point_field::sizeOf(type);
  std::memcpy(b.data(), p, n);
  if (big_endian != (std::endian::native == std::endian::big)) {
    std::reverse(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
  }
  switch (type) {
    case point_field::kInt8: {
      std::int8_t v = 0;
      std::memcpy(&v, b.data(), 1);
      return v;
    }
    case point_field::kUint8:
      return b[0];
    case point_field::kInt16: {
      std::int16_t v = 0;
      std::memcpy(&v, b.data(), 2);
      return v;
    }
    case point_field::kUint16: {
      std::uint16_t v = 0;
      std::memcpy(&v, b.data(), 2);
      return v;
    }
    case point_field::kInt32: {
      std::int32_t v = 0;
      std::memcpy(&v, b.data(), 4);
      return v;
    }
    case point_field::kUint32: {
      std::uint32_t v = 0;
      std::memcpy(&v, b.data(), 4);
      return v;
    }
    case point_field::kFloat32: {
      float v = 0;
      std::memcpy(&v, b.data(), 4);
      return v;
    }
    default: {
      double v = 0;
      std::memcpy(&v, b.data(), 8);
      return v;
    }
  }
}

std::optional<Slot> findField(const PointCloud2& m, const std::string& what, const char* name,
                              bool coordinate) {
  for (std::size_t i = 0; i < m.fields.size(); ++i) {
    const PointField& f = m.fields[i];
    if (f.name != name) {
      continue;
    }
    const std::string where =
        what + ": PointCloud2.fields[" + std::to_string(i) + "] (" + name + ")";
    const std::size_t size = point_field::sizeOf(f.datatype);
    if (size == 0) {
      throw ValidationError(where + ".datatype: " + std::to_string(f.datatype) +
                            " is not a PointField datatype (1..8)");
    }
    if (coordinate && f.datatype != point_field::kFloat32 && f.datatype != point_field::kFloat64) {
      throw ValidationError(where + ".datatype: " + std::to_string(f.datatype) +
                            ", expected 7 (FLOAT32) or 8 (FLOAT64)");
    }
    if (f.count < 1) {
      throw ValidationError(where + ".count: is 0, expected >= 1");
    }
    if (static_cast<std::uint64_t>(f.offset) + size > m.point_step) {
      throw ValidationError(where + ".offset: " + std::to_string(f.offset) + " + " +
                            std::to_string(size) + " bytes exceeds point_step " +
                            std::to_string(m.point_step));
    }
    return Slot{f.offset, f.datatype};
  }
  if (coordinate) {
    throw ValidationError(what + ": PointCloud2.fields: no field named '" + name + "'");
  }
  return std::nullopt;
}

}  // namespace

DecodedCloud decodePointCloud(const PointCloud2& m, const std::string& what) {
  if (m.point_step == 0 && static_cast<std::uint64_t>(m.width) * m.height > 0) {
    throw ValidationError(what + ": PointCloud2.point_step: is 0");
  }
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(m.width) * m.point_step;
  if (m.row_step < row_bytes) {
    throw ValidationError(what + ": PointCloud2.row_step: " + std::to_string(m.row_step) +
                          " is less than width " + std::to_string(m.width) + " x point_step " +
                          std::to_string(m.point_step));
  }
  const std::uint64_t expected = static_cast<std::uint64_t>(m.height) * m.row_step;
  if (m.data.size() < expected) {
    throw ValidationError(what + ": PointCloud2.data: " + std::to_string(m.data.size()) +
                          " bytes, expected height " + std::to_string(m.height) + " x row_step " +
                          std::to_string(m.row_step) + " = " + std::to_string(expected));
  }
  const Slot fx = *findField(m, what, "x", true);
  const Slot fy = *findField(m, what, "y", true);
  const Slot fz = *findField(m, what, "z", true);
  const std::optional<Slot> fi = findField(m, what, "intensity", false);

  DecodedCloud out;
  const std::size_t n = static_cast<std::size_t>(m.width) * m.height;
  out.cloud.xyz.reserve(n);
  if (fi) {
    out.cloud.intensity.reserve(n);
  }
  const bool be = m.is_bigendian;
  for (std::uint32_t r = 0; r < m.height; ++r) {
    const std::uint8_t* row = m.data.data() + static_cast<std::size_t>(r) * m.row_step;
    for (std::uint32_t c = 0; c < m.width; ++c) {
      const std::uint8_t* p = row + static_cast<std::size_t>(c) * m.point_step;
      const srq::Point3f xyz(static_cast<float>(readElement(p + fx.offset, fx.type, be)),
                             static_cast<float>(readElement(p + fy.offset, fy.type, be)),
                             static_cast<float>(readElement(p + fz.offset, fz.type, be)));
      if (!xyz.allFinite()) {
        ++out.dropped_non_finite;
        continue;
      }
      out.cloud.xyz.push_back(xyz);
      if (fi) {
        out.cloud.intensity.push_back(
            static_cast<float>(readElement(p + fi->offset, fi->type, be)));
      }
    }
  }
  return out;
}

PointCloud2 encodePointCloud(const srq::PointCloud& cloud, const RosHeader& header) {
  return point_field::xyziMessage<PointCloud2>(cloud, header);
}

}  // namespace srq::bag
