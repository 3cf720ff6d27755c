#include "srq/risk/lane_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include "srq/base/errors.hpp"
#include "srq/risk/route.hpp"

namespace srq {
namespace {

namespace fs = std::filesystem;

const std::string kDataDir = SRQ_DATA_DIR;
const std::string kTJunction = kDataDir + "/lanes/t_junction.yaml";
const std::string kLanelet2 = kDataDir + "/lanelet2/mapping_example.osm";

std::string av2MapPath() {
  for (const auto& entry : fs::directory_iterator(kDataDir + "/av2_7fab2350")) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("log_map_archive_") && name.ends_with(".json")) {
      return entry.path().string();
    }
  }
  return {};
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A per-test scratch directory for broken copies of the real files.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("srq_lane_io_" + std::to_string(::getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
    fs::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  TempDir(TempDir&&) = delete;
  TempDir& operator=(TempDir&&) = delete;

  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

// Replaces the first occurrence of `from` (which must exist) by `to`.
std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test setup: '" << from << "' not found";
  if (pos != std::string::npos) {
    text.replace(pos, from.size(), to);
  }
  return text;
}

// Runs f, expects exception E whose message contains every string in `parts`.
template <typename E, typename F>
void expectError(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception thrown";
  } catch (const E& e) {
    const std::string msg = e.what();
    for (const auto& part : parts) {
      EXPECT_NE(msg.find(part), std::string::npos)
          << "message '" << msg << "' lacks '" << part << "'";
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

void expectSameMaps(const LaneMap& a, const LaneMap& b) {
  ASSERT_EQ(a.size(), b.size());
  for (const Lane& la : a.lanes()) {
    const Lane* lb = b.find(la.id);
    ASSERT_NE(lb, nullptr) << la.id;
    EXPECT_EQ(la.width_m, lb->width_m) << la.id;
    EXPECT_EQ(la.speed_limit_mps, lb->speed_limit_mps) << la.id;
    EXPECT_EQ(la.is_intersection, lb->is_intersection) << la.id;
    EXPECT_EQ(la.successors, lb->successors) << la.id;
    EXPECT_EQ(la.predecessors, lb->predecessors) << la.id;
    ASSERT_EQ(la.centerline.points().size(), lb->centerline.points().size()) << la.id;
    for (std::size_t i = 0; i < la.centerline.points().size(); ++i) {
      EXPECT_EQ(la.centerline.points()[i], lb->centerline.points()[i]) << la.id << " " << i;
    }
  }
}

// ----------------------------------------------------------------------------------------------
// Formats

TEST(LaneMapFormat, ParsesNamesAndGuessesExtensions) {
  EXPECT_EQ(parseLaneMapFormat("yaml"), LaneMapFormat::kYaml);
  EXPECT_EQ(parseLaneMapFormat("lanelet2"), LaneMapFormat::kLanelet2);
  EXPECT_EQ(parseLaneMapFormat("av2"), LaneMapFormat::kAv2);
  EXPECT_EQ(parseLaneMapFormat("YAML"), std::nullopt);
  EXPECT_EQ(parseLaneMapFormat("osm"), std::nullopt);
  EXPECT_EQ(guessLaneMapFormat("a/b.yml"), LaneMapFormat::kYaml);
  EXPECT_EQ(guessLaneMapFormat("a/b.YAML"), LaneMapFormat::kYaml);
  EXPECT_EQ(guessLaneMapFormat("x.osm"), LaneMapFormat::kLanelet2);
  EXPECT_EQ(guessLaneMapFormat("log_map_archive_1.json"), LaneMapFormat::kAv2);
  EXPECT_EQ(guessLaneMapFormat("dir.osm/file"), std::nullopt);
  EXPECT_EQ(guessLaneMapFormat("noext"), std::nullopt);
  EXPECT_EQ(laneMapFormatName(LaneMapFormat::kLanelet2), "lanelet2");
}

TEST(LaneMapFormat, OptionsValidate) {
  std::string why;
  EXPECT_TRUE(Lanelet2Options{}.IsValid(&why));
  EXPECT_TRUE(Av2Options{}.IsValid(&why));
  Lanelet2Options l2;
  l2.resample_step_m = 0.0;
  EXPECT_FALSE(l2.IsValid(&why));
  EXPECT_NE(why.find("resample_step_m"), std::string::npos);
  l2 = {};
  l2.origin_lat_deg = 95.0;
  EXPECT_FALSE(l2.IsValid(&why));
  EXPECT_THROW(loadLanelet2Osm(kLanelet2, l2), InvalidArgument);
  Av2Options av2;
  av2.default_speed_limit_mps = -1.0;
  EXPECT_FALSE(av2.IsValid(&why));
  EXPECT_NE(why.find("default_speed_limit_mps"), std::string::npos);
}

// ----------------------------------------------------------------------------------------------
// srq YAML
//
//                  6 |   ^ 5
//                    v   |
//   11 <------ 10 <-------- 9     westbound  y = +1.75
//    1 ------>  2  --------> 3    eastbound  y = -1.75 (ego on 1), left turn 4: 1 -> 5

TEST(LaneMapYaml, LoadsTheTJunction) {
  const LaneMap map = loadLaneMapYaml(kTJunction);
  ASSERT_EQ(map.size(), 12U);
  EXPECT_EQ(map.at(1).successors, (std::vector<LaneId>{2, 4}));
  // Predecessors are filled in from successors: 5 is entered by the left turn 4 and right turn 12.
  EXPECT_EQ(map.at(5).predecessors, (std::vector<LaneId>{4, 12}));
  EXPECT_TRUE(map.at(4).is_intersection);
  EXPECT_FALSE(map.at(1).is_intersection);
  for (const Lane& lane : map.lanes()) {
    EXPECT_EQ(lane.width_m, 3.5);
    EXPECT_NEAR(lane.speed_limit_mps, 13.89, 1e-12);
    for (LaneId s : lane.successors) {  // lanes connect end to start
      EXPECT_LT((lane.centerline.points().back() - map.at(s).centerline.points().front()).norm(),
                1e-9)
          << lane.id << " -> " << s;
    }
  }
  // Left turn: a quarter circle of radius 5.25 m in 6 chords (points rounded to 1 mm).
  const Lane& turn = map.at(4);
  EXPECT_NEAR(turn.centerline.curvatureAt(turn.centerline.length_m() / 2), 1.0 / 5.25, 1e-3);
  const double chords = 12.0 * 5.25 * std::sin(std::numbers::pi / 24.0);
  EXPECT_NEAR(turn.centerline.length_m(), chords, 2e-3);
  // Route 1 -> 4 -> 5: 56.5 m approach, the turn, 56.5 m exit.
  const Route route = Route::build(map, {1, 4, 5});
  EXPECT_NEAR(route.length_m(), 56.5 + chords + 56.5, 2e-3);
}

TEST(LaneMapYaml, RoundTripsExactly) {
  const TempDir tmp;
  const LaneMap map = loadLaneMapYaml(kTJunction);
  const std::string out = tmp.path("t.yaml");
  writeLaneMapYaml(map, out);
  expectSameMaps(map, loadLaneMapYaml(out));
  // Lanelet2-derived coordinates are arbitrary doubles: they must survive the text form too.
  const LaneMap osm = loadLanelet2Osm(kLanelet2);
  const std::string out2 = tmp.path("osm.yaml");
  writeLaneMapYaml(osm, out2);
  expectSameMaps(osm, loadLaneMapYaml(out2));
  EXPECT_THROW(writeLaneMapYaml(map, tmp.path("no/such/dir/x.yaml")), IoError);
}

TEST(LaneMapYaml, BrokenCopiesNameFileAndLane) {
  const TempDir tmp;
  const std::string text = readText(kTJunction);
  ASSERT_FALSE(text.empty());
  // Truncated inside a flow list: not YAML any more.
  const auto cut = text.find("centerline: [[") + 20;
  std::string p = tmp.write("truncated.yaml", text.substr(0, cut));
  expectError<ParseError>([&] { loadLaneMapYaml(p); }, {p});

  p = tmp.write("missing_id.yaml",
                replaceOnce(text, "  - id: 3  # eastbound exit\n    width_m", "  - width_m"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lanes[2]", "'id'"});

  p = tmp.write("dangling.yaml", replaceOnce(text, "successors: [2, 4]", "successors: [2, 99]"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 1", "successor 99"});

  p = tmp.write("one_point.yaml",
                replaceOnce(text, "[[-60.0, -1.75], [-3.5, -1.75]]", "[[-60.0, -1.75]]"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 1", "fewer than 2"});

  // Two identical points are one distinct point.
  p = tmp.write("coincident.yaml", replaceOnce(text, "[[-60.0, -1.75], [-3.5, -1.75]]",
                                               "[[-3.5, -1.75], [-3.5, -1.75]]"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 1", "fewer than 2"});

  p = tmp.write("zero_width.yaml", replaceOnce(text, "width_m: 3.5", "width_m: 0"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 1", "width_m"});

  p = tmp.write("negative_width.yaml", replaceOnce(text, "width_m: 3.5", "width_m: -3.5"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 1", "width_m"});

  p = tmp.write("nan.yaml", replaceOnce(text, "[[-60.0, -1.75]", "[[.nan, -1.75]"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 1", "centerline[0]"});

  p = tmp.write("typo.yaml", replaceOnce(text, "width_m: 3.5", "widht_m: 3.5"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 1", "widht_m"});

  p = tmp.write("bad_type.yaml", replaceOnce(text, "width_m: 3.5", "width_m: wide"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 1", "width_m"});

  p = tmp.write("duplicate.yaml", replaceOnce(text, "- id: 3  #", "- id: 2  #"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "lane 2", "duplicate"});

  p = tmp.write("version.yaml", replaceOnce(text, "version: 1", "version: 2"));
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "version"});

  const std::string missing = tmp.path("does_not_exist.yaml");
  expectError<IoError>([&] { loadLaneMapYaml(missing); }, {missing});
}

// ----------------------------------------------------------------------------------------------
// Lanelet2 OSM

TEST(Lanelet2Projection, MatchesTheEllipsoidNearTheOrigin) {
  // Along the central meridian y is the meridian arc; for a small step it is M * dphi with the
  // WGS84 meridional radius M = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5. East of the origin at its
  // latitude, x = N cos(phi) dlambda to first order (N the prime-vertical radius).
  constexpr double a = 6378137.0;
  constexpr double f = 1.0 / 298.257223563;
  constexpr double e2 = f * (2.0 - f);
  const double phi = 49.0 * std::numbers::pi / 180.0;
  const double w = 1.0 - e2 * std::sin(phi) * std::sin(phi);
  const double m = a * (1.0 - e2) / std::pow(w, 1.5);
  const double n = a / std::sqrt(w);
  const double dphi_deg = 0.001;  // ~111 m
  const Position2d north = projectLocalTransverseMercator(49.0 + dphi_deg, 8.4, 49.0, 8.4);
  EXPECT_NEAR(north.x(), 0.0, 1e-9);
  EXPECT_NEAR(north.y(), m * dphi_deg * std::numbers::pi / 180.0, 1e-3);
  const Position2d east = projectLocalTransverseMercator(49.0, 8.4 + dphi_deg, 49.0, 8.4);
  EXPECT_NEAR(east.x(), n * std::cos(phi) * dphi_deg * std::numbers::pi / 180.0, 1e-3);
  // The parallel curves north of the tangent line: y = x^2 tan(phi) / (2 N) to first order.
  EXPECT_NEAR(east.y(), east.x() * east.x() * std::tan(phi) / (2.0 * n), 1e-4);
  const Position2d origin = projectLocalTransverseMercator(49.0, 8.4, 49.0, 8.4);
  EXPECT_NEAR(origin.norm(), 0.0, 1e-9);
}

TEST(Lanelet2Osm, LoadsAllRoadLaneletsOfTheExampleMap) {
  LaneMapLoadReport report;
  const LaneMap map = loadLanelet2Osm(kLanelet2, Lanelet2Options{}, &report);
  ASSERT_EQ(map.size(), 337U);
  // 371 lanelets in the file: 14 bicycle_lane, 8 crosswalk, 8 highway, 2 rail, 2 walkway skipped.
  EXPECT_EQ(report.skipped_lanelets, 34U);
  std::size_t links = 0;
  std::size_t with_successor = 0;
  std::vector<double> widths;
  for (const Lane& lane : map.lanes()) {
    widths.push_back(lane.width_m);
    EXPECT_EQ(lane.speed_limit_mps, 13.89);
    with_successor += lane.successors.empty() ? 0 : 1;
    for (LaneId s : lane.successors) {
      ++links;
      const Lane& next = map.at(s);
      // Mutual, and geometrically continuous: both centerlines meet where the bounds are shared.
      EXPECT_NE(std::find(next.predecessors.begin(), next.predecessors.end(), lane.id),
                next.predecessors.end())
          << lane.id << " -> " << s;
      EXPECT_LT((lane.centerline.points().back() - next.centerline.points().front()).norm(), 0.01)
          << lane.id << " -> " << s;
    }
  }
  // Widths: the file's own geometry does NOT keep every road lanelet within 2-6 m. 65 of 337 lie
  // outside under any bound-distance definition (mean, median or mid-point distance; checked with
  // an independent script): e.g. lanelet 45554, 8.3 m between two straight 2-point bounds, and
  // lanelet 9037740909199276460, whose right bound is a 126 m road border against a 24 m left
  // bound (23.7 m mean width). So pin the distribution.
  std::sort(widths.begin(), widths.end());
  const auto in_2_6 =
      std::count_if(widths.begin(), widths.end(), [](double w) { return w >= 2.0 && w <= 6.0; });
  EXPECT_EQ(in_2_6, 272);
  EXPECT_GT(widths.front(), 1.0);  // lanelet 4819270741178254817: 1.06 m
  EXPECT_LT(widths.back(), 24.0);  // lanelet 9037740909199276460: 23.7 m
  EXPECT_NEAR(widths[widths.size() / 2], 4.2, 0.05);
  // Successors: an independent script over the file (bounds oriented as here, end node ids of A ==
  // start node ids of B) finds 313 links from 297 lanelets; matching by position within 1 cm gives
  // the same set.
  EXPECT_EQ(links, 313U);
  EXPECT_EQ(with_successor, 297U);
  // Lanelet 42440 (first in the file) lies in Karlsruhe, about 2 km from the origin.
  const Lane& first = map.at(42440);
  EXPECT_LT(first.centerline.points().front().norm(), 3000.0);
}

TEST(Lanelet2Osm, UsesLocalXYTagsWhenPresent) {
  const TempDir tmp;
  // One lanelet 10 m long and 3 m wide, given in local_x/local_y; lat/lon are deliberately far off.
  const std::string osm = R"(<?xml version="1.0"?>
<osm version="0.6">
  <node id="1" lat="0" lon="0"><tag k="local_x" v="0"/><tag k="local_y" v="0"/></node>
  <node id="2" lat="0" lon="0"><tag k="local_x" v="10"/><tag k="local_y" v="0"/></node>
  <node id="3" lat="0" lon="0"><tag k="local_x" v="0"/><tag k="local_y" v="-3"/></node>
  <node id="4" lat="0" lon="0"><tag k="local_x" v="10"/><tag k="local_y" v="-3"/></node>
  <node id="5" lat="0" lon="0"><tag k="local_x" v="20"/><tag k="local_y" v="0"/></node>
  <node id="6" lat="0" lon="0"><tag k="local_x" v="20"/><tag k="local_y" v="-3"/></node>
  <way id="10"><nd ref="2"/><nd ref="1"/></way>
  <way id="11"><nd ref="3"/><nd ref="4"/></way>
  <way id="12"><nd ref="2"/><nd ref="5"/></way>
  <way id="13"><nd ref="4"/><nd ref="6"/></way>
  <relation id="100"><member type="way" ref="10" role="left"/><member type="way" ref="11" role="right"/>
    <tag k="type" v="lanelet"/><tag k="speed_limit" v="30"/></relation>
  <relation id="101"><member type="way" ref="12" role="left"/><member type="way" ref="13" role="right"/>
    <tag k="type" v="lanelet"/><tag k="subtype" v="road"/><tag k="speed_limit" v="20 mph"/></relation>
  <relation id="102"><member type="way" ref="12" role="left"/><member type="way" ref="13" role="right"/>
    <tag k="type" v="lanelet"/><tag k="subtype" v="crosswalk"/></relation>
</osm>)";
  const std::string p = tmp.write("local.osm", osm);
  LaneMapLoadReport report;
  const LaneMap map = loadLanelet2Osm(p, Lanelet2Options{}, &report);
  ASSERT_EQ(map.size(), 2U);
  EXPECT_EQ(report.skipped_lanelets, 1U);
  const Lane& a = map.at(100);
  // The left way 10 runs against the travel direction and is flipped: centerline y = -1.5, +x.
  EXPECT_NEAR(a.centerline.points().front().x(), 0.0, 1e-12);
  EXPECT_NEAR(a.centerline.points().front().y(), -1.5, 1e-12);
  EXPECT_NEAR(a.centerline.points().back().x(), 10.0, 1e-12);
  EXPECT_NEAR(a.width_m, 3.0, 1e-12);
  EXPECT_NEAR(a.speed_limit_mps, 30.0 / 3.6, 1e-12);
  EXPECT_NEAR(map.at(101).speed_limit_mps, 20.0 * 0.44704, 1e-12);
  EXPECT_EQ(a.successors, std::vector<LaneId>{101});
  EXPECT_EQ(map.at(101).predecessors, std::vector<LaneId>{100});

  const std::string half =
      tmp.write("half.osm", replaceOnce(osm, R"(<tag k="local_x" v="10"/><tag k="local_y" v="0"/>)",
                                        R"(<tag k="local_x" v="10"/>)"));
  expectError<ValidationError>([&] { loadLanelet2Osm(half); }, {half, "node 2", "local_y"});
  const std::string speed =
      tmp.write("speed.osm", replaceOnce(osm, R"(v="20 mph")", R"(v="fast")"));
  expectError<ValidationError>([&] { loadLanelet2Osm(speed); }, {speed, "lanelet 101", "fast"});
}

// Keeps only the first <nd> line of the given way.
std::string keepFirstNd(std::string text, const std::string& way_id) {
  const auto start = text.find("<way id='" + way_id + "'");
  EXPECT_NE(start, std::string::npos);
  const auto after_first = text.find('\n', text.find("<nd ", start)) + 1;
  auto pos = after_first;
  while (text.compare(text.find_first_not_of(' ', pos), 4, "<nd ") == 0) {
    pos = text.find('\n', pos) + 1;
  }
  text.erase(after_first, pos - after_first);
  return text;
}

TEST(Lanelet2Osm, BrokenCopiesNameFileAndElement) {
  const TempDir tmp;
  const std::string text = readText(kLanelet2);
  ASSERT_FALSE(text.empty());

  std::string p = tmp.write("truncated.osm", text.substr(0, text.size() / 2));
  expectError<ParseError>([&] { loadLanelet2Osm(p); }, {p, "XML"});

  p = tmp.write("missing_id.osm",
                replaceOnce(text, "<relation id='42440' visible", "<relation visible"));
  expectError<ValidationError>([&] { loadLanelet2Osm(p); }, {p, "relation #0", "id"});

  p = tmp.write("dangling_way.osm",
                replaceOnce(text, "ref='44574' role='left'", "ref='999999999' role='left'"));
  expectError<ValidationError>([&] { loadLanelet2Osm(p); },
                               {p, "lanelet 42440", "left way 999999999", "not in the file"});

  // Way 44574 (left bound of lanelet 42440) refers to a node that does not exist.
  const auto way = text.find("<way id='44574'");
  ASSERT_NE(way, std::string::npos);
  const auto nd = text.find("<nd ref='", way);
  const std::string first_nd = text.substr(nd, text.find("/>", nd) + 2 - nd);
  std::string broken = text;
  broken.replace(nd, first_nd.size(), "<nd ref='999999998' />");
  p = tmp.write("dangling_node.osm", broken);
  expectError<ValidationError>([&] { loadLanelet2Osm(p); },
                               {p, "way 44574", "node 999999998", "not in the file"});

  p = tmp.write("one_point.osm", keepFirstNd(text, "44574"));
  expectError<ValidationError>([&] { loadLanelet2Osm(p); },
                               {p, "lanelet", "way 44574", "fewer than 2 nodes"});

  // Both bounds the same way: zero width.
  p = tmp.write("coincident.osm",
                replaceOnce(text, "ref='44584' role='right'", "ref='44574' role='right'"));
  expectError<ValidationError>([&] { loadLanelet2Osm(p); }, {p, "lanelet 42440", "coincide"});

  p = tmp.write("nan.osm", replaceOnce(text, "lat='49.00345654351'", "lat='nan'"));
  expectError<ValidationError>([&] { loadLanelet2Osm(p); }, {p, "node 38992", "lat"});

  p = tmp.write("no_left.osm", replaceOnce(text, "role='left'", "role='leftish'"));
  expectError<ValidationError>([&] { loadLanelet2Osm(p); }, {p, "lanelet 42440", "'left'"});

  const std::string missing = tmp.path("does_not_exist.osm");
  expectError<IoError>([&] { loadLanelet2Osm(missing); }, {missing});
}

// ----------------------------------------------------------------------------------------------
// Argoverse 2 map JSON

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
};

// Ego positions from the sweep pose CSV (columns found by header name).
std::vector<Pose2> sweepPositions() {
  std::ifstream in(kDataDir + "/av2_7fab2350/sweep_poses_city_SE3_egovehicle.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string col; std::getline(hs, col, ',');) {
    header.push_back(col);
  }
  const auto col = [&header](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t ix = col("tx_m");
  const std::size_t iy = col("ty_m");
  EXPECT_LT(ix, header.size());
  EXPECT_LT(iy, header.size());
  std::vector<Pose2> out;
  while (std::getline(in, line)) {
    if (line.empty()) {
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) {
      cells.push_back(c);
    }
    out.push_back({std::stod(cells.at(ix)), std::stod(cells.at(iy))});
  }
  return out;
}

TEST(Av2MapJson, LoadsAllLaneSegmentsAndEgoIsOnALane) {
  const std::string path = av2MapPath();
  ASSERT_FALSE(path.empty());
  LaneMapLoadReport report;
  const LaneMap map = loadAv2MapJson(path, Av2Options{}, &report);
  ASSERT_EQ(map.size(), 183U);
  // The archive is cropped: 21 successor and 14 predecessor links leave the file.
  EXPECT_EQ(report.dropped_dangling_links, 35U);
  std::size_t intersections = 0;
  for (const Lane& lane : map.lanes()) {
    EXPECT_GT(lane.width_m, 1.0) << lane.id;
    EXPECT_LT(lane.width_m, 10.0) << lane.id;
    EXPECT_EQ(lane.speed_limit_mps, 11.18);
    intersections += lane.is_intersection ? 1 : 0;
    for (LaneId s : lane.successors) {
      const Lane& next = map.at(s);
      EXPECT_NE(std::find(next.predecessors.begin(), next.predecessors.end(), lane.id),
                next.predecessors.end());
      // Boundaries of consecutive segments share end points, so the centerlines meet.
      EXPECT_LT((lane.centerline.points().back() - next.centerline.points().front()).norm(), 0.05)
          << lane.id << " -> " << s;
    }
  }
  EXPECT_GT(intersections, 0U);
  EXPECT_LT(intersections, map.size());
  // Segment 38109167 (the first in the file) is an intersection lane.
  EXPECT_TRUE(map.at(38109167).is_intersection);

  const auto poses = sweepPositions();
  ASSERT_EQ(poses.size(), 2U);
  for (const Pose2& pose : poses) {
    const Position2d ego(pose.x_m, pose.y_m);
    double best = std::numeric_limits<double>::infinity();
    for (const Lane& lane : map.lanes()) {
      const FrenetPoint f = lane.centerline.project(ego);
      if (f.s_m >= 0.0 && f.s_m <= lane.centerline.length_m()) {
        best = std::min(best, std::abs(f.d_m));
      }
    }
    EXPECT_LE(best, 2.0) << pose.x_m << ", " << pose.y_m;
  }
}

TEST(Av2MapJson, BrokenCopiesNameFileAndSegment) {
  const TempDir tmp;
  const std::string path = av2MapPath();
  const std::string text = readText(path);
  ASSERT_FALSE(text.empty());
  const nlohmann::json original = nlohmann::json::parse(text);
  const std::string seg = "38109167";

  std::string p = tmp.write("truncated.json", text.substr(0, text.size() / 2));
  expectError<ParseError>([&] { loadAv2MapJson(p); }, {p, "JSON"});

  nlohmann::json j = original;
  j["lane_segments"][seg].erase("id");
  p = tmp.write("missing_id.json", j.dump());
  expectError<ValidationError>([&] { loadAv2MapJson(p); }, {p, "\"38109167\"", "'id'"});

  // A dangling successor is dropped and counted by default, and an error on request.
  j = original;
  j["lane_segments"][seg]["successors"].push_back(123456789);
  p = tmp.write("dangling.json", j.dump());
  LaneMapLoadReport report;
  const LaneMap map = loadAv2MapJson(p, Av2Options{}, &report);
  EXPECT_EQ(report.dropped_dangling_links, 36U);
  EXPECT_EQ(map.at(38109167).successors, std::vector<LaneId>{38109400});
  Av2Options strict;
  strict.drop_dangling_links = false;
  expectError<ValidationError>([&] { loadAv2MapJson(p, strict); },
                               {p, "lane segment", "not in the file"});
  // A closed map (links only inside the file) loads in strict mode; the corruption is still caught.
  nlohmann::json closed = original;
  std::set<std::string> keys;
  for (const auto& item : closed["lane_segments"].items()) {
    keys.insert(item.key());
  }
  for (const auto& item : closed["lane_segments"].items()) {
    for (const char* key : {"successors", "predecessors"}) {
      nlohmann::json kept = nlohmann::json::array();
      for (const auto& id : item.value()[key]) {
        if (keys.contains(std::to_string(id.get<long long>()))) {
          kept.push_back(id);
        }
      }
      item.value()[key] = kept;
    }
  }
  p = tmp.write("closed.json", closed.dump());
  EXPECT_EQ(loadAv2MapJson(p, strict).size(), 183U);
  closed["lane_segments"][seg]["successors"].push_back(123456789);
  p = tmp.write("closed_dangling.json", closed.dump());
  expectError<ValidationError>([&] { loadAv2MapJson(p, strict); },
                               {p, "lane segment 38109167", "successor 123456789"});

  j = original;
  j["lane_segments"][seg]["left_lane_boundary"].erase(1);
  p = tmp.write("one_point.json", j.dump());
  expectError<ValidationError>([&] { loadAv2MapJson(p); },
                               {p, "lane segment 38109167", "left bound", "fewer than 2"});

  j = original;
  j["lane_segments"][seg]["right_lane_boundary"] = j["lane_segments"][seg]["left_lane_boundary"];
  p = tmp.write("coincident.json", j.dump());
  expectError<ValidationError>([&] { loadAv2MapJson(p); },
                               {p, "lane segment 38109167", "coincide"});

  // JSON has no NaN literal: a NaN written by Python's json is a parse error, a null a bad value.
  j = original;
  j["lane_segments"][seg]["left_lane_boundary"][0]["x"] = nullptr;
  p = tmp.write("null.json", j.dump());
  expectError<ValidationError>([&] { loadAv2MapJson(p); },
                               {p, "lane segment 38109167", "left_lane_boundary[0]"});
  const std::string nan_text = replaceOnce(text, "\"x\": 5272.94", "\"x\": NaN");
  p = tmp.write("nan.json", nan_text);
  expectError<ParseError>([&] { loadAv2MapJson(p); }, {p});

  j = original;
  j.erase("lane_segments");
  p = tmp.write("no_lanes.json", j.dump());
  expectError<ValidationError>([&] { loadAv2MapJson(p); }, {p, "lane_segments"});

  const std::string missing = tmp.path("does_not_exist.json");
  expectError<IoError>([&] { loadAv2MapJson(missing); }, {missing});
}

// Inputs found by tests/fuzz (fuzz_lanes_*): each once escaped as a non-srq exception or crashed.
TEST(LaneMapFuzzRegressions, Av2NumberBeyondDoubleIsAParseError) {
  const TempDir tmp;
  // nlohmann::json throws out_of_range (not parse_error) for a number that overflows a double.
  const std::string p =
      tmp.write("huge.json", R"({"lane_segments": {"1": {"id": 1, "left_lane_boundary": )"
                             R"([{"x": 1e400, "y": 0}]}}})");
  expectError<ParseError>([&] { loadAv2MapJson(p); }, {p, "JSON"});
}

TEST(LaneMapFuzzRegressions, Lanelet2BoundThousandsOfKmLongIsRejectedNotResampled) {
  const TempDir tmp;
  // Node 3 has no local_x/local_y, so it is projected from lat/lon 0/0: 5500 km from the origin
  // (49, 8.4). Resampling that bound at 0.5 m took 11 million samples (a hang).
  const std::string p = tmp.write(
      "far_node.osm",
      "<osm>\n"
      "<node id='1' lat='0' lon='0'><tag k='local_x' v='0'/><tag k='local_y' v='2'/></node>\n"
      "<node id='2' lat='0' lon='0'><tag k='local_x' v='10'/><tag k='local_y' v='2'/></node>\n"
      "<node id='3' lat='0' lon='0'/>\n"
      "<node id='4' lat='0' lon='0'><tag k='local_x' v='10'/><tag k='local_y' v='-1'/></node>\n"
      "<way id='10'><nd ref='1'/><nd ref='2'/></way>\n"
      "<way id='11'><nd ref='3'/><nd ref='4'/></way>\n"
      "<relation id='20'><member type='way' ref='10' role='left'/>"
      "<member type='way' ref='11' role='right'/><tag k='type' v='lanelet'/></relation>\n"
      "</osm>\n");
  expectError<ValidationError>([&] { loadLanelet2Osm(p); }, {p, "lanelet 20", "samples"});
}

// A flow-map key "!centerline:" (a tag on an empty node) is a null key: yaml-cpp's as<string>()
// threw its own BadConversion out of the loader.
TEST(LaneMapFuzzRegressions, YamlKeyThatIsNotANameIsAValidationError) {
  const TempDir tmp;
  const std::string p =
      tmp.write("null_key.yaml",
                "version: 1\nlanes:\n  - {id: 1,!centerline: [[0, 0], [10, 0]], width_m: 3.5}\n");
  expectError<ValidationError>([&] { loadLaneMapYaml(p); }, {p, "a key that is not a plain name"});
  const std::string stored =
      std::string(SRQ_SOURCE_DIR) + "/tests/fuzz/regressions/lanes_yaml_null_key.yaml";
  expectError<ValidationError>([&] { loadLaneMapYaml(stored); }, {stored, "not a plain name"});
}

TEST(LaneMapLoad, DispatchesByFormat) {
  EXPECT_EQ(loadLaneMap(kTJunction, LaneMapFormat::kYaml).size(), 12U);
  EXPECT_EQ(loadLaneMap(kLanelet2, LaneMapFormat::kLanelet2).size(), 337U);
  LaneMapLoadReport report;
  EXPECT_EQ(loadLaneMap(av2MapPath(), LaneMapFormat::kAv2, {}, {}, &report).size(), 183U);
  EXPECT_EQ(report.dropped_dangling_links, 35U);
  // The wrong parser for a file is a ParseError, not a crash.
  EXPECT_THROW(loadLaneMap(kLanelet2, LaneMapFormat::kAv2), ParseError);
  EXPECT_THROW(loadLaneMap(av2MapPath(), LaneMapFormat::kLanelet2), ParseError);
}

}  // namespace
}  // namespace srq
