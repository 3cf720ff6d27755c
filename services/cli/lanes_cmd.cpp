// `srq lanes`: load a lane map (srq YAML, Lanelet2 OSM or Argoverse 2 JSON), print a summary,
// optionally list the lanes near a point (to find a route's ids), measure a route through it and
// convert the map to srq's YAML lane format.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/risk/route.hpp"
#include "srq/services/cli_registry.hpp"

namespace srq::cli {
namespace {

struct LanesArgs {
  std::string map_path;
  std::string format;
  std::string origin;
  std::string route;
  std::string out_yaml;
  std::string near;
  double radius_m = 10.0;
};

std::vector<std::string> splitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) {
    parts.push_back(part);
  }
  return parts;
}

double parseNumber(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) {
    throw InvalidArgument(what + ": '" + text + "' is not a number");
  }
  return v;
}

/// --format, else the format the file's extension names.
LaneMapFormat laneMapFormatOf(const LanesArgs& args) {
  if (!args.format.empty()) {
    const auto parsed = parseLaneMapFormat(args.format);
    if (!parsed) {
      throw InvalidArgument("--format: '" + args.format + "' is not one of yaml, lanelet2, av2");
    }
    return *parsed;
  }
  const auto guessed = guessLaneMapFormat(args.map_path);
  if (!guessed) {
    throw InvalidArgument(args.map_path +
                          ": cannot tell the format from the extension; pass --format");
  }
  return *guessed;
}

/// The Lanelet2 options with the --origin projection origin, if given.
Lanelet2Options lanelet2Options(const LanesArgs& args) {
  Lanelet2Options lanelet2;
  if (!args.origin.empty()) {
    const auto parts = splitCommas(args.origin);
    if (parts.size() != 2) {
      throw InvalidArgument("--origin: expected LAT,LON, got '" + args.origin + "'");
    }
    lanelet2.origin_lat_deg = parseNumber(parts[0], "--origin latitude");
    lanelet2.origin_lon_deg = parseNumber(parts[1], "--origin longitude");
    std::string why;
    if (!lanelet2.IsValid(&why)) {
      throw InvalidArgument("--origin: " + why);
    }
  }
  return lanelet2;
}

/// Lane count, widths, length, links and what the loader left out.
void printMapSummary(const LanesArgs& args, LaneMapFormat format, const LaneMap& map,
                     const LaneMapLoadReport& report) {
  std::vector<double> widths;
  double total_length_m = 0.0;
  std::size_t links = 0;
  std::size_t intersections = 0;
  for (const Lane& lane : map.lanes()) {
    widths.push_back(lane.width_m);
    total_length_m += lane.centerline.length_m();
    links += lane.successors.size();
    intersections += lane.is_intersection ? 1 : 0;
  }
  std::sort(widths.begin(), widths.end());
  const auto median = [&widths] {
    const std::size_t n = widths.size();
    return n % 2 == 1 ? widths[n / 2] : 0.5 * (widths[n / 2 - 1] + widths[n / 2]);
  };
  std::cout << "map:              " << args.map_path << " (" << laneMapFormatName(format) << ")\n";
  std::cout << "lanes:            " << map.size() << " (" << intersections
            << " in intersections)\n";
  if (!widths.empty()) {
    std::cout << "width_m:          min " << widths.front() << ", median " << median() << ", max "
              << widths.back() << "\n";
  }
  std::cout << "total length:     " << total_length_m << " m\n";
  std::cout << "successor links:  " << links << "\n";
  if (report.skipped_lanelets > 0) {
    std::cout << "skipped lanelets: " << report.skipped_lanelets << " (not a road subtype)\n";
  }
  if (report.dropped_dangling_links > 0) {
    std::cout << "dropped links:    " << report.dropped_dangling_links
              << " (to lanes outside the file)\n";
  }
}

/// --near: the lanes within --radius of the point, nearest first, with their successors.
void printLanesNear(const LanesArgs& args, const LaneMap& map) {
  const auto parts = splitCommas(args.near);
  if (parts.size() != 2) {
    throw InvalidArgument("--near: expected X,Y [m] in the map frame, got '" + args.near + "'");
  }
  if (!(args.radius_m > 0.0)) {
    throw InvalidArgument("--radius: must be > 0 m");
  }
  const Position2d p(parseNumber(parts[0], "--near x"), parseNumber(parts[1], "--near y"));
  const std::vector<LaneId> near = map.lanesNear(p, args.radius_m);
  std::cout << "near:             " << near.size() << " lane(s) within " << args.radius_m
            << " m of (" << p.x() << ", " << p.y() << "), nearest first\n";
  for (const LaneId id : near) {
    const Lane& lane = map.at(id);
    const FrenetPoint f = lane.centerline.project(p);
    std::string succ;
    for (const LaneId s : lane.successors) {
      succ += (succ.empty() ? "" : ",") + std::to_string(s);
    }
    std::cout << "  lane " << id << ": " << lane.centerline.distanceTo(p) << " m away, s " << f.s_m
              << " of " << lane.centerline.length_m() << " m, width " << lane.width_m << " m"
              << (lane.is_intersection ? ", in an intersection" : "")
              << ", successors: " << (succ.empty() ? "none" : succ) << "\n";
  }
}

/// --route: the lane ids, built into a route (each a successor of the one before).
void printRoute(const LanesArgs& args, const LaneMap& map) {
  std::vector<LaneId> ids;
  for (const auto& part : splitCommas(args.route)) {
    std::size_t used = 0;
    long long id = 0;
    try {
      id = std::stoll(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size()) {
      throw InvalidArgument("--route: '" + part + "' is not a lane id");
    }
    ids.push_back(id);
  }
  const Route route = Route::build(map, ids);
  std::cout << "route:            " << args.route << ", " << route.length_m() << " m\n";
}

void runLanes(const LanesArgs& args) {
  const LaneMapFormat format = laneMapFormatOf(args);
  const Lanelet2Options lanelet2 = lanelet2Options(args);
  LaneMapLoadReport report;
  const LaneMap map = loadLaneMap(args.map_path, format, lanelet2, Av2Options{}, &report);
  std::cout << std::fixed << std::setprecision(2);
  printMapSummary(args, format, map, report);
  if (!args.near.empty()) {
    printLanesNear(args, map);
  }
  if (!args.route.empty()) {
    printRoute(args, map);
  }
  if (!args.out_yaml.empty()) {
    writeLaneMapYaml(map, args.out_yaml);
    std::cout << "wrote:            " << args.out_yaml << "\n";
  }
}

void addLanesCommand(CLI::App& app) {
  auto args = std::make_shared<LanesArgs>();
  CLI::App* cmd = app.add_subcommand(
      "lanes", "Load a lane map, print a summary, measure a route, convert to srq YAML");
  cmd->add_option("--map", args->map_path, "Lane map file (.yaml, Lanelet2 .osm, AV2 .json)")
      ->required();
  cmd->add_option("--format", args->format,
                  "yaml | lanelet2 | av2 (default: from the file extension)");
  cmd->add_option("--origin", args->origin,
                  "LAT,LON [deg] projection origin for Lanelet2 (default 49.0,8.4)");
  cmd->add_option("--route", args->route,
                  "Comma-separated lane ids, each a successor of the one before");
  cmd->add_option("--out-yaml", args->out_yaml, "Write the map in srq's YAML lane format");
  cmd->add_option("--near", args->near,
                  "X,Y [m] map frame: list the lanes near this point with their successors");
  cmd->add_option("--radius", args->radius_m, "[m] search radius of --near")->capture_default_str();
  cmd->callback([args] { runLanes(*args); });
}

const CommandRegistrar kRegisterLanes{5, "lanes", &addLanesCommand};

}  // namespace
}  // namespace srq::cli
