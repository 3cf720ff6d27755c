// Cloud readers. KITTI .bin is read directly (one fread of float32 records); PCD goes through
// PCL's PCDReader into a PCLPointCloud2 blob so that ascii, binary and binary_compressed files and
// any field layout work, and a missing intensity field is not an error.
#include "srq/mapping/cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

#include "srq/risk/errors.hpp"

namespace srq::mapping {
namespace {

bool finite3(float x, float y, float z) {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
}

PointCloud readBin(const std::string& path, std::size_t floats_per_record, CloudReadStats& stats) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    throw IoError(path + ": cannot open file");
  }
  const auto size = static_cast<std::size_t>(in.tellg());
  const std::size_t record_bytes = floats_per_record * sizeof(float);
  if (size % record_bytes != 0) {
    throw ParseError(path + ": file size " + std::to_string(size) +
                     " bytes is not a multiple of the " + std::to_string(record_bytes) +
                     "-byte record (" + std::to_string(floats_per_record) + " x float32)");
  }
  const std::size_t n = size / record_bytes;
  stats.points_read = n;
  PointCloud cloud;
  cloud.reserve(n);
  in.seekg(0);
  // Chunked reads: no second whole-file buffer.
  constexpr std::size_t kChunkRecords = 4096;
  std::vector<float> chunk(kChunkRecords * floats_per_record);
  for (std::size_t done = 0; done < n;) {
    const std::size_t m = std::min(kChunkRecords, n - done);
    if (!in.read(reinterpret_cast<char*>(chunk.data()),
                 static_cast<std::streamsize>(m * record_bytes))) {
      throw IoError(path + ": read failed");
    }
    for (std::size_t i = 0; i < m; ++i) {
      const float* r = &chunk[i * floats_per_record];
      if (!finite3(r[0], r[1], r[2])) {
        ++stats.points_dropped_nonfinite;
        continue;
      }
      cloud.xyz.emplace_back(r[0], r[1], r[2]);
      cloud.intensity.push_back(r[3]);
    }
    done += m;
  }
  return cloud;
}

// Reads one scalar of a PCD field as float, whatever its stored type.
float fieldValue(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::UINT8:
      return static_cast<float>(*p);
    case pcl::PCLPointField::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::FLOAT32:
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields) {
    if (f.name == name) {
      return &f;
    }
  }
  return nullptr;
}

PointCloud readPcd(const std::string& path, CloudReadStats& stats) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) {
      throw IoError(path + ": cannot open file");
    }
  }
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  int result = -1;
  try {
    result = reader.read(path, blob);
  } catch (const std::exception& e) {
    throw ParseError(path + ": not a readable PCD file (" + e.what() + ")");
  }
  if (result < 0) {
    throw ParseError(path + ": not a readable PCD file (bad header or truncated data)");
  }
  const pcl::PCLPointField* fx = findField(blob, "x");
  const pcl::PCLPointField* fy = findField(blob, "y");
  const pcl::PCLPointField* fz = findField(blob, "z");
  if (fx == nullptr || fy == nullptr || fz == nullptr) {
    throw ParseError(path + ": PCD has no x, y, z fields");
  }
  const pcl::PCLPointField* fi = findField(blob, "intensity");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.data.size() < n * blob.point_step) {
    throw ParseError(path + ": PCD data shorter than its header says");
  }
  stats.points_read = n;
  PointCloud cloud;
  cloud.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* rec = blob.data.data() + i * blob.point_step;
    const float x = fieldValue(rec + fx->offset, fx->datatype);
    const float y = fieldValue(rec + fy->offset, fy->datatype);
    const float z = fieldValue(rec + fz->offset, fz->datatype);
    if (!finite3(x, y, z)) {
      ++stats.points_dropped_nonfinite;
      continue;
    }
    cloud.xyz.emplace_back(x, y, z);
    cloud.intensity.push_back(fi != nullptr ? fieldValue(rec + fi->offset, fi->datatype) : 0.0F);
  }
  if (fi == nullptr) {
    cloud.intensity.clear();
  }
  return cloud;
}

}  // namespace

std::optional<CloudFormat> cloudFormatFromName(std::string_view name) {
  if (name == "kitti") {
    return CloudFormat::kKitti;
  }
  if (name == "kitti5") {
    return CloudFormat::kKitti5;
  }
  if (name == "pcd") {
    return CloudFormat::kPcd;
  }
  return std::nullopt;
}

std::string_view cloudFormatName(CloudFormat format) {
  switch (format) {
    case CloudFormat::kKitti:
      return "kitti";
    case CloudFormat::kKitti5:
      return "kitti5";
    case CloudFormat::kPcd:
      return "pcd";
  }
  return "unknown";
}

PointCloud readCloud(const std::string& path, CloudFormat format, CloudReadStats* stats) {
  CloudReadStats local;
  PointCloud cloud;
  switch (format) {
    case CloudFormat::kKitti:
      cloud = readBin(path, 4, local);
      break;
    case CloudFormat::kKitti5:
      cloud = readBin(path, 5, local);
      break;
    case CloudFormat::kPcd:
      cloud = readPcd(path, local);
      break;
  }
  if (stats != nullptr) {
    *stats = local;
  }
  if (cloud.empty()) {
    throw ValidationError(path + ": no finite point (" + std::to_string(local.points_read) +
                          " records, " + std::to_string(local.points_dropped_nonfinite) +
                          " non-finite)");
  }
  return cloud;
}

void writeKittiBin(const PointCloud& cloud, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) {
    throw IoError(path + ": cannot open file for writing");
  }
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float rec[4] = {cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z(),
                          cloud.hasIntensity() ? cloud.intensity[i] : 0.0F};
    out.write(reinterpret_cast<const char*>(rec), sizeof(rec));
  }
  if (!out) {
    throw IoError(path + ": write failed");
  }
}

}  // namespace srq::mapping
