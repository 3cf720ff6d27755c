// Visibility raster exports. PGM and its YAML are written by hand (exact bytes, no dependency);
// images are read and PNGs written with OpenCV (any image map_server accepts); the YAML of a
// map_server map is a data file, parsed here with yaml-cpp (configuration stays in services/).
#include "srq/mapping/grid_io.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>  // the IMREAD_* flags only (codecs.hpp reads)
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "srq/base/errors.hpp"
#include "srq/mapping/codecs.hpp"
#include "srq/mapping/opencv_logging.hpp"

namespace srq::mapping {
namespace {

[[maybe_unused]] const bool kOpenCvQuietAtStart = quietOpenCvLogging();

namespace fs = std::filesystem;

std::uint8_t pgmValue(CellState s) {
  switch (s) {
    case CellState::kOccupied:
      return kPgmOccupied;
    case CellState::kVisible:
      return kPgmVisible;
    case CellState::kOccluded:
      break;
  }
  return kPgmOccluded;
}

template <typename T>
T yamlValue(const YAML::Node& root, const std::string& key, const std::string& file) {
  const YAML::Node n = root[key];
  if (!n) {
    throw ValidationError(file + ": key '" + key + "' is missing");
  }
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw ValidationError(file + ": key '" + key + "' has the wrong type");
  }
}

}  // namespace

void writeVisibilityPgm(const VisibilityGrid& grid, const std::string& pgm_path,
                        const std::string& yaml_path) {
  const GridGeometry& g = grid.geometry;
  {
    std::ofstream out(pgm_path, std::ios::binary);
    if (!out) {
      throw IoError(pgm_path + ": cannot open file for writing");
    }
    out << "P5\n# srq visibility raster (map_server trinary)\n"
        << g.width << " " << g.height << "\n255\n";
    std::vector<char> row(static_cast<std::size_t>(g.width));
    for (int r = 0; r < g.height; ++r) {
      const int j = g.height - 1 - r;  // top image row = largest y
      for (int i = 0; i < g.width; ++i) {
        row[static_cast<std::size_t>(i)] = static_cast<char>(pgmValue(grid.at({i, j})));
      }
      out.write(row.data(), static_cast<std::streamsize>(row.size()));
    }
    if (!out) {
      throw IoError(pgm_path + ": write failed");
    }
  }
  const fs::path pgm = fs::absolute(pgm_path);
  const fs::path yaml_dir = fs::absolute(yaml_path).parent_path();
  const std::string image = pgm.parent_path() == yaml_dir ? pgm.filename().string() : pgm.string();
  std::ofstream out(yaml_path);
  if (!out) {
    throw IoError(yaml_path + ": cannot open file for writing");
  }
  std::ostringstream s;
  s << std::setprecision(10);
  s << "image: " << image << "\n"
    << "resolution: " << g.resolution_m << "\n"
    << "origin: [" << g.origin_m.x() << ", " << g.origin_m.y() << ", 0.0]\n"
    << "negate: 0\n"
    << "occupied_thresh: 0.65\n"
    << "free_thresh: 0.196\n"
    << "mode: trinary\n";
  out << s.str();
  if (!out) {
    throw IoError(yaml_path + ": write failed");
  }
}

VisibilityGrid readVisibilityPgm(const std::string& yaml_path) {
  if (!std::ifstream(yaml_path)) {
    throw IoError(yaml_path + ": cannot open file");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::Exception& e) {
    throw ParseError(yaml_path + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) {
    throw ParseError(yaml_path + ": not a map_server YAML (expected a map of keys)");
  }
  const auto image = yamlValue<std::string>(root, "image", yaml_path);
  const auto resolution = yamlValue<double>(root, "resolution", yaml_path);
  const auto origin = yamlValue<std::vector<double>>(root, "origin", yaml_path);
  const int negate = root["negate"] ? yamlValue<int>(root, "negate", yaml_path) : 0;
  const double occ_th =
      root["occupied_thresh"] ? yamlValue<double>(root, "occupied_thresh", yaml_path) : 0.65;
  const double free_th =
      root["free_thresh"] ? yamlValue<double>(root, "free_thresh", yaml_path) : 0.196;
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw ValidationError(yaml_path + ": key 'resolution' must be > 0");
  }
  if (origin.size() != 3 || !std::isfinite(origin[0]) || !std::isfinite(origin[1])) {
    throw ValidationError(yaml_path + ": key 'origin' must be [x, y, yaw]");
  }
  if (origin[2] != 0.0) {
    throw ValidationError(yaml_path + ": key 'origin': rotated maps (yaw != 0) are not supported");
  }
  if (negate != 0 && negate != 1) {
    throw ValidationError(yaml_path + ": key 'negate' must be 0 or 1");
  }
  if (!(free_th >= 0.0 && free_th < occ_th && occ_th <= 1.0)) {
    throw ValidationError(yaml_path + ": keys 'free_thresh' < 'occupied_thresh' in [0, 1] needed");
  }
  if (root["mode"]) {
    const auto mode = yamlValue<std::string>(root, "mode", yaml_path);
    if (mode != "trinary") {
      throw ValidationError(yaml_path + ": key 'mode' must be trinary (got " + mode + ")");
    }
  }
  fs::path img_path(image);
  if (img_path.is_relative()) {
    img_path = fs::path(yaml_path).parent_path() / img_path;
  }
  if (!std::ifstream(img_path)) {
    throw IoError(yaml_path + ": cannot open its image " + img_path.string());
  }
  quietOpenCvLogging();
  cv::Mat img;
  codecs::imread(img_path.string(), cv::IMREAD_UNCHANGED, img);
  if (img.empty()) {
    throw ParseError(yaml_path + ": image " + img_path.string() + " is not a readable image");
  }
  if (img.depth() != CV_8U) {
    throw ParseError(yaml_path + ": image " + img_path.string() + " must have 8-bit channels");
  }
  if (img.channels() == 3 || img.channels() == 4) {
    cv::Mat grey;
    cv::cvtColor(img, grey, img.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    img = grey;
  } else if (img.channels() != 1) {
    throw ParseError(yaml_path + ": image " + img_path.string() +
                     " has an unsupported channel count");
  }
  GridGeometry g;
  g.origin_m = Position2d(origin[0], origin[1]);
  g.resolution_m = resolution;
  g.width = img.cols;
  g.height = img.rows;
  VisibilityGrid grid = VisibilityGrid::filled(g, CellState::kOccluded);
  for (int r = 0; r < img.rows; ++r) {
    const int j = g.height - 1 - r;
    for (int i = 0; i < img.cols; ++i) {
      const double v = img.at<std::uint8_t>(r, i);
      const double p = negate != 0 ? v / 255.0 : (255.0 - v) / 255.0;
      CellState s = CellState::kOccluded;
      if (p > occ_th) {
        s = CellState::kOccupied;
      } else if (p < free_th) {
        s = CellState::kVisible;
      }
      grid.at({i, j}) = s;
    }
  }
  return grid;
}

std::vector<std::int8_t> toOccupancyGridData(const VisibilityGrid& grid) {
  std::vector<std::int8_t> data(grid.cells.size());
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    switch (grid.cells[i]) {
      case CellState::kOccupied:
        data[i] = 100;
        break;
      case CellState::kVisible:
        data[i] = 0;
        break;
      case CellState::kOccluded:
      default:
        data[i] = -1;
        break;
    }
  }
  return data;
}

VisibilityGrid fromOccupancyGridData(const GridGeometry& geometry,
                                     const std::vector<std::int8_t>& data) {
  if (data.size() != geometry.cellCount()) {
    throw InvalidArgument("fromOccupancyGridData: " + std::to_string(data.size()) +
                          " values for a " + std::to_string(geometry.width) + " x " +
                          std::to_string(geometry.height) + " grid");
  }
  VisibilityGrid grid = VisibilityGrid::filled(geometry, CellState::kOccluded);
  for (std::size_t i = 0; i < data.size(); ++i) {
    // Signed on purpose: -1 is "unknown" in nav_msgs/OccupancyGrid.
    const int v = static_cast<int>(data[i]);  // NOLINT(bugprone-signed-char-misuse)
    if (v > 100) {
      throw InvalidArgument("fromOccupancyGridData: value " + std::to_string(v) + " at index " +
                            std::to_string(i) + " exceeds 100");
    }
    if (v >= 65) {
      grid.cells[i] = CellState::kOccupied;
    } else if (v >= 0 && v <= 19) {
      grid.cells[i] = CellState::kVisible;
    }
  }
  return grid;
}

}  // namespace srq::mapping
