// Cloud readers. KITTI .bin is read directly (one fread of float32 records); PCD goes through
// PCL's PCDReader into a PCLPointCloud2 blob so that ascii, binary and binary_compressed files and
// any field layout work, and a missing intensity field is not an error. The reader itself runs in
// the codecs plugin (srq/mapping/codecs.hpp: libpcl_io stays out of every srq binary).
#include "srq/mapping/cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/mapping/codecs.hpp"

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
      std::int8_t v = 0;
      std::memcpy(&v, p, 1);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::UINT8:
      return static_cast<float>(*p);
    case pcl::PCLPointField::INT16: {
      std::int16_t v = 0;
      std::memcpy(&v, p, 2);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v = 0;
      std::memcpy(&v, p, 2);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v = 0;
      std::memcpy(&v, p, 4);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v = 0;
      std::memcpy(&v, p, 4);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::FLOAT64: {
      double v = 0;
      std::memcpy(&v, p, 8);
      return static_cast<float>(v);
    }
    case pcl::PCLPointField::FLOAT32:
    default: {
      float v = 0;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Bytes of one scalar of a PCD field type; 0 for a type PCL could not map (e.g. TYPE F, SIZE 2).
std::size_t fieldBytes(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

// A field srq reads must have a known scalar type and lie inside the point record; otherwise
// fieldValue would read past the record (and, for the last point, past the data).
void checkField(const pcl::PCLPointField& f, std::uint32_t point_step, const std::string& path) {
  const std::size_t bytes = fieldBytes(f.datatype);
  if (bytes == 0) {
    throw ParseError(path + ": PCD field '" + f.name + "' has an unsupported TYPE/SIZE");
  }
  if (static_cast<std::uint64_t>(f.offset) + bytes > point_step) {
    throw ParseError(path + ": PCD field '" + f.name + "' (offset " + std::to_string(f.offset) +
                     ", " + std::to_string(bytes) + " bytes) lies outside the " +
                     std::to_string(point_step) + "-byte point record");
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

// Largest COUNT / WIDTH / HEIGHT / POINTS value (PCL keeps them as uint32).
constexpr long long kMaxCount = 0xFFFFFFFFLL;
// Largest point record (SIZE x COUNT summed over the fields) srq accepts: PCL adds the record up in
// an int, and real layouts (x y z intensity ring time, even 308-value descriptors) are far below.
constexpr std::uint64_t kMaxPointBytes = 65536;
// Largest cloud body (POINTS x point record) srq accepts, 1 GiB: a lidar sweep is a few MB, and PCL
// allocates the whole body (twice for binary_compressed) before reading it.
constexpr std::uint64_t kMaxCloudBytes = std::uint64_t{1} << 30;
// An LZF stream expands at most 88-fold (a 3-byte back reference copies at most 264 bytes), so a
// binary_compressed body claiming more than that is not LZF data.
constexpr std::uint64_t kMaxLzfRatio = 88;

// PCL's PCDReader keeps parsing header lines after DATA until the first line whose first token it
// does not know; a body line that starts with a keyword (prefix match, as PCL compares) re-declares
// the fields, sizes, counts or data offset after srq checked them (a binary body starting
// "COLUMNS..." crashed PCL). Returns the keyword PCL would act on after DATA, or "" if none. Empty,
// comment and VERSION lines PCL skips and reads on, as here: a binary body may well start with
// '\n' or '#'. Reads from `in` and leaves it where it was.
std::string keywordAfterData(std::istream& in) {
  static constexpr std::array<std::string_view, 10> kKeywords = {
      "FIELDS", "COLUMNS", "SIZE",      "TYPE",   "COUNT",
      "WIDTH",  "HEIGHT",  "VIEWPOINT", "POINTS", "DATA"};
  auto starts = [](const std::string& token, std::string_view k) {
    return token.compare(0, k.size(), k) == 0;
  };
  auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  const auto start = in.tellg();
  std::string found;
  std::string line;
  while (std::getline(in, line)) {
    const auto first = std::find_if_not(line.begin(), line.end(), space);
    const std::string token(first, std::find_if(first, line.end(), space));
    if (line.empty() || starts(token, "#") || starts(token, "VERSION")) {
      continue;
    }
    for (const std::string_view k : kKeywords) {
      if (starts(token, k)) {
        found = std::string(k);
      }
    }
    break;  // PCL stops at the first line it does not know
  }
  in.clear();
  in.seekg(start);
  return found;
}

// A PCD TYPE letter with its SIZE (already 1, 2, 4 or 8): I and U of any size (newer PCL writes
// 8-byte integers; srq reads none of them as x/y/z/intensity, checkField), F of 4 or 8 bytes.
bool knownPcdType(const std::string& type, long long size) {
  if (type == "F") {
    return size == 4 || size == 8;
  }
  return type == "I" || type == "U";
}

// PCL's PCDReader can crash on garbage, so the header is checked here first: known keywords in
// order (FIELDS, SIZE, TYPE, COUNT before DATA), consistent field counts and types, WIDTH x HEIGHT
// == POINTS, a bounded point record and body, no header keyword after DATA, and for binary data a
// file long enough for all points. Each step throws ParseError naming the file and the problem.
class PcdHeaderCheck {
 public:
  explicit PcdHeaderCheck(const std::string& path)
      : path_(path), in_(path, std::ios::binary | std::ios::ate) {
    if (!in_) {
      throw IoError(path + ": cannot open file");
    }
    file_size_ = static_cast<std::size_t>(in_.tellg());
    in_.seekg(0);
  }

  /// Reads the header line by line up to DATA, then checks the body against it.
  void run() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_no_;
      if (line_no_ > 64) {
        fail("no DATA line in the first 64 lines");
      }
      if (line.empty()) {
        continue;  // PCL skips empty lines, and only those
      }
      checkPclLine(line, line_no_);
      std::istringstream ls(line);
      std::string key;
      ls >> key;
      if (key[0] == '#') {
        continue;  // a comment, for PCL too (it compares the first token)
      }
      std::vector<std::string> vals;
      for (std::string v; ls >> v;) {
        vals.push_back(v);
      }
      if (key == "DATA" && vals.size() == 1) {
        checkData(vals[0]);
        return;
      }
      readHeaderLine(key, vals);
    }
    fail("no DATA line");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError(path_ + ": not a valid PCD file (" + what + ")");
  }

  // PCL splits a line at spaces, tabs and CRs after trimming every isspace() character, srq's
  // check at every isspace() character: the two agree unless a line holds a vertical tab or form
  // feed. A blank line that is not empty ends PCL's header (and is a point without values in an
  // ASCII body).
  void checkPclLine(const std::string& line, int no) const {
    if (line.find_first_of("\v\f") != std::string::npos) {
      fail("line " + std::to_string(no) + " holds a vertical tab or form feed");
    }
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      fail("line " + std::to_string(no) + " is blank but not empty");
    }
  }

  long long toInt(const std::string& v) const {
    std::size_t used = 0;
    long long x = -1;
    try {
      x = std::stoll(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    // PCL stores counts, widths and heights as uint32: larger values are not a PCD file, and
    // the products below stay far from overflow.
    if (used != v.size() || x < 0 || x > kMaxCount) {
      fail("line " + std::to_string(line_no_) + ": '" + v + "' is not a count");
    }
    return x;
  }

  // PCL requires FIELDS, SIZE, TYPE, COUNT in this order (each line sizes what the next reads).
  void onceAfter(bool done, bool prerequisite, const char* what) const {
    if (done) {
      fail(std::string(what) + " given twice");
    }
    if (!prerequisite) {
      fail(std::string(what) + " before FIELDS, SIZE, TYPE in this order");
    }
  }

  void checkFieldCount(const std::vector<std::string>& vals, const char* what) const {
    if (vals.size() != names_.size()) {
      fail(std::string(what) + " has " + std::to_string(vals.size()) + " entries for " +
           std::to_string(names_.size()) + " fields");
    }
  }

  /// A header line before DATA: FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, POINTS, or one that
  /// is skipped (VERSION, VIEWPOINT).
  void readHeaderLine(const std::string& key, const std::vector<std::string>& vals) {
    if (key == "VERSION" || key == "VIEWPOINT") {
    } else if (key == "FIELDS") {
      onceAfter(!names_.empty(), true, "FIELDS");
      if (vals.empty()) {
        fail("FIELDS names no field");
      }
      names_ = vals;
    } else if (key == "SIZE") {
      readSizes(vals);
    } else if (key == "TYPE") {
      readTypes(vals);
    } else if (key == "COUNT") {
      readCounts(vals);
    } else if (key == "WIDTH" && vals.size() == 1) {
      width_ = toInt(vals[0]);
    } else if (key == "HEIGHT" && vals.size() == 1) {
      height_ = toInt(vals[0]);
    } else if (key == "POINTS" && vals.size() == 1) {
      points_ = toInt(vals[0]);
    } else {
      fail("line " + std::to_string(line_no_) + " starts with '" + key.substr(0, 20) + "'");
    }
  }

  void readSizes(const std::vector<std::string>& vals) {
    onceAfter(!sizes_.empty(), !names_.empty(), "SIZE");
    checkFieldCount(vals, "SIZE");
    for (const auto& v : vals) {
      const long long size = toInt(v);
      if (size != 1 && size != 2 && size != 4 && size != 8) {
        fail("SIZE '" + v + "' is not 1, 2, 4 or 8 bytes");
      }
      sizes_.push_back(size);
    }
  }

  void readTypes(const std::vector<std::string>& vals) {
    onceAfter(!types_.empty(), !sizes_.empty(), "TYPE");
    checkFieldCount(vals, "TYPE");
    for (std::size_t k = 0; k < vals.size(); ++k) {
      if (!knownPcdType(vals[k], sizes_[k])) {
        fail("field '" + names_[k].substr(0, 20) + "': TYPE '" + vals[k].substr(0, 20) +
             "' with SIZE " + std::to_string(sizes_[k]) + " is not a PCD type");
      }
    }
    types_ = vals;
  }

  void readCounts(const std::vector<std::string>& vals) {
    onceAfter(!counts_.empty(), !types_.empty(), "COUNT");
    checkFieldCount(vals, "COUNT");
    for (std::size_t k = 0; k < vals.size(); ++k) {
      const long long count = toInt(vals[k]);
      if (count == 0) {
        fail("field '" + names_[k].substr(0, 20) + "': COUNT 0");
      }
      counts_.push_back(count);
    }
  }

  /// COUNT of field k (1 when the header has no COUNT line).
  std::uint64_t countOf(std::size_t k) const {
    return static_cast<std::uint64_t>(k < counts_.size() ? counts_[k] : 1);
  }

  /// The DATA line: the header is complete and consistent, and the body fits it.
  void checkData(const std::string& mode) {
    if (mode != "ascii" && mode != "binary" && mode != "binary_compressed") {
      fail("DATA must be ascii, binary or binary_compressed");
    }
    if (types_.empty() || width_ < 0 || points_ < 0) {
      fail("FIELDS, SIZE, TYPE, WIDTH and POINTS must come before DATA");
    }
    // Each factor is <= kMaxCount (< 2^32), a size <= 8 and the point record is bounded, so no
    // unsigned product below overflows 64 bits, except POINTS x point size, which is checked.
    if (static_cast<std::uint64_t>(width_) * static_cast<std::uint64_t>(height_) !=
        static_cast<std::uint64_t>(points_)) {
      fail("WIDTH x HEIGHT != POINTS");
    }
    std::uint64_t point_bytes = 0;
    for (std::size_t k = 0; k < sizes_.size(); ++k) {
      point_bytes += static_cast<std::uint64_t>(sizes_[k]) * countOf(k);
      if (point_bytes > kMaxPointBytes) {
        fail("point record (SIZE x COUNT over the fields) larger than " +
             std::to_string(kMaxPointBytes) + " bytes");
      }
    }
    const auto header_bytes = static_cast<std::uint64_t>(in_.tellg());
    const std::string keyword = keywordAfterData(in_);
    if (!keyword.empty()) {
      fail("the line after DATA starts with header keyword '" + keyword + "'");
    }
    std::uint64_t data_bytes = 0;
    const bool huge =
        __builtin_mul_overflow(static_cast<std::uint64_t>(points_), point_bytes, &data_bytes);
    if (mode == "binary" && (huge || file_size_ < header_bytes + data_bytes)) {
      fail("binary data shorter than POINTS x point size");
    }
    if (huge || data_bytes > kMaxCloudBytes) {
      fail("POINTS x point size is more than " + std::to_string(kMaxCloudBytes) + " bytes");
    }
    if (mode == "ascii") {
      checkAsciiBody();
    }
    if (mode == "binary_compressed") {
      checkCompressedSizes(header_bytes, data_bytes);
    }
  }

  // PCL's ASCII body reader trusts the token count of each line (a short or garbled line crashed
  // it), so every point line is checked here: exactly one number per value.
  void checkAsciiBody() {
    std::uint64_t values_per_point = 0;
    for (std::size_t k = 0; k < names_.size(); ++k) {
      values_per_point += countOf(k);
    }
    std::uint64_t seen = 0;
    int body_line = line_no_;
    std::string line;
    while (seen < static_cast<std::uint64_t>(points_) && std::getline(in_, line)) {
      ++body_line;
      if (line.empty()) {
        continue;  // PCL skips empty lines, and only those
      }
      checkPclLine(line, body_line);
      std::istringstream ls(line);
      std::uint64_t tokens = 0;
      for (std::string v; ls >> v; ++tokens) {
        char* end = nullptr;
        (void)std::strtod(v.c_str(), &end);
        if (end != v.c_str() + v.size()) {
          fail("line " + std::to_string(body_line) + ": '" + v.substr(0, 20) + "' is not a number");
        }
      }
      if (tokens != values_per_point) {
        fail("line " + std::to_string(body_line) + " has " + std::to_string(tokens) +
             " values, expected " + std::to_string(values_per_point));
      }
      ++seen;
    }
    if (seen < static_cast<std::uint64_t>(points_)) {
      fail("ascii data has " + std::to_string(seen) + " of " + std::to_string(points_) + " points");
    }
  }

  // uint32 compressed size, uint32 uncompressed size (host order, as PCL writes them), LZF data.
  // PCL unpacks POINTS records into a buffer of the stored uncompressed size without comparing
  // the two (a crash when it is smaller), so that is checked here.
  void checkCompressedSizes(std::uint64_t header_bytes, std::uint64_t data_bytes) {
    std::array<std::uint32_t, 2> stored = {0, 0};
    if (!in_.read(reinterpret_cast<char*>(stored.data()), sizeof(stored))) {
      fail("binary_compressed data has no size header");
    }
    if (stored[1] != data_bytes) {
      fail("binary_compressed: uncompressed size " + std::to_string(stored[1]) +
           " is not POINTS x point size " + std::to_string(data_bytes));
    }
    if (file_size_ < header_bytes + sizeof(stored) + stored[0]) {
      fail("binary_compressed data shorter than its compressed size");
    }
    if (static_cast<std::uint64_t>(stored[1]) > kMaxLzfRatio * stored[0]) {
      fail("binary_compressed: uncompressed size " + std::to_string(stored[1]) + " is more than " +
           std::to_string(kMaxLzfRatio) + " x the compressed size " + std::to_string(stored[0]));
    }
  }

  const std::string& path_;
  std::ifstream in_;
  std::size_t file_size_ = 0;
  std::vector<std::string> names_;
  std::vector<long long> sizes_;
  std::vector<std::string> types_;
  std::vector<long long> counts_;
  long long width_ = -1;
  long long height_ = 1;
  long long points_ = -1;
  int line_no_ = 0;
};

void checkPcdHeader(const std::string& path) { PcdHeaderCheck(path).run(); }

PointCloud readPcd(const std::string& path, CloudReadStats& stats) {
  checkPcdHeader(path);
  pcl::PCLPointCloud2 blob;
  std::string error;
  const int result = codecs::readPcd(path, blob, error);  // PCL's reader, in the codecs plugin
  if (!error.empty()) {
    throw ParseError(path + ": not a readable PCD file (" + error + ")");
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
  for (const pcl::PCLPointField* f : {fx, fy, fz, fi}) {
    if (f != nullptr) {
      checkField(*f, blob.point_step, path);
    }
  }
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
    const std::array<float, 4> rec = {cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z(),
                                      cloud.hasIntensity() ? cloud.intensity[i] : 0.0F};
    out.write(reinterpret_cast<const char*>(rec.data()), sizeof(rec));
  }
  if (!out) {
    throw IoError(path + ": write failed");
  }
}

}  // namespace srq::mapping
