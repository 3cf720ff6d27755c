// Visibility raster exports: exact PGM bytes and orientation, the map_server YAML, round trips,
// the OccupancyGrid int8 layout, and bad YAML/PGM files with their error types.
#include "srq/mapping/grid_io.hpp"

#include <gtest/gtest.h>

#include "mapping/test_utils.hpp"
#include "srq/base/errors.hpp"

namespace srq::mapping {
namespace {

//   3 x 2 grid, origin (10, -4), 0.5 m cells; row 0 is the smallest y:
//     row 1 (y in [-3.5, -3)):  V O #
//     row 0 (y in [-4, -3.5)):  # V O        (# occupied, V visible, O occluded)
//   The PGM's top image row is row 1 (largest y).
VisibilityGrid smallGrid() {
  GridGeometry g;
  g.origin_m = Position2d(10.0, -4.0);
  g.resolution_m = 0.5;
  g.width = 3;
  g.height = 2;
  VisibilityGrid v = VisibilityGrid::filled(g, CellState::kOccluded);
  v.at({0, 0}) = CellState::kOccupied;
  v.at({1, 0}) = CellState::kVisible;
  v.at({0, 1}) = CellState::kVisible;
  v.at({2, 1}) = CellState::kOccupied;
  return v;
}

TEST(GridIo, PgmBytesAndOrientation) {
  const auto dir = test::tempDir("pgm");
  writeVisibilityPgm(smallGrid(), (dir / "v.pgm").string(), (dir / "v.yaml").string());
  const std::string pgm = test::readBytes(dir / "v.pgm");
  ASSERT_EQ(pgm.rfind("P5\n", 0), 0U);
  const std::string pixels = pgm.substr(pgm.size() - 6);
  EXPECT_NE(pgm.find("\n3 2\n255\n"), std::string::npos);
  // Top row first: row 1 = V O #, then row 0 = # V O.
  const std::string expected = {static_cast<char>(254), static_cast<char>(205),
                                static_cast<char>(0),   static_cast<char>(0),
                                static_cast<char>(254), static_cast<char>(205)};
  EXPECT_EQ(pixels, expected);
  const std::string yaml = test::readBytes(dir / "v.yaml");
  EXPECT_NE(yaml.find("image: v.pgm\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("resolution: 0.5\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("origin: [10, -4, 0.0]\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("negate: 0\n"), std::string::npos);
  EXPECT_NE(yaml.find("occupied_thresh: 0.65\n"), std::string::npos);
  EXPECT_NE(yaml.find("free_thresh: 0.196\n"), std::string::npos);
  EXPECT_NE(yaml.find("mode: trinary\n"), std::string::npos);
}

TEST(GridIo, PgmRoundTrip) {
  const auto dir = test::tempDir("pgm_rt");
  const VisibilityGrid v = smallGrid();
  writeVisibilityPgm(v, (dir / "v.pgm").string(), (dir / "v.yaml").string());
  const VisibilityGrid r = readVisibilityPgm((dir / "v.yaml").string());
  EXPECT_EQ(r.geometry.width, 3);
  EXPECT_EQ(r.geometry.height, 2);
  EXPECT_DOUBLE_EQ(r.geometry.resolution_m, 0.5);
  EXPECT_DOUBLE_EQ(r.geometry.origin_m.x(), 10.0);
  EXPECT_DOUBLE_EQ(r.geometry.origin_m.y(), -4.0);
  EXPECT_EQ(r.cells, v.cells);
  // The lower-left pixel's corner is the origin: the cell containing (10.1, -3.9) is (0, 0).
  EXPECT_EQ(r.stateAt({10.1, -3.9}), CellState::kOccupied);
}

TEST(GridIo, OccupancyGridDataAndInverse) {
  const VisibilityGrid v = smallGrid();
  const std::vector<std::int8_t> data = toOccupancyGridData(v);
  EXPECT_EQ(data, (std::vector<std::int8_t>{100, 0, -1, 0, -1, 100}));  // row 0 first, no flip
  EXPECT_EQ(fromOccupancyGridData(v.geometry, data).cells, v.cells);
  const VisibilityGrid other = fromOccupancyGridData(v.geometry, {19, 20, 64, 65, -5, 100});
  EXPECT_EQ(other.cells, (std::vector<CellState>{CellState::kVisible, CellState::kOccluded,
                                                 CellState::kOccluded, CellState::kOccupied,
                                                 CellState::kOccluded, CellState::kOccupied}));
  EXPECT_THROW(fromOccupancyGridData(v.geometry, {0, 0}), InvalidArgument);
  EXPECT_THROW(fromOccupancyGridData(v.geometry, {0, 0, 0, 0, 0, 101}), InvalidArgument);
}

TEST(GridIo, BadYamlAndImagesGiveTheirErrors) {
  const auto dir = test::tempDir("pgm_bad");
  writeVisibilityPgm(smallGrid(), (dir / "v.pgm").string(), (dir / "good.yaml").string());
  auto expectThrowNaming = [&](const std::string& name, const std::string& text, auto tag,
                               const std::string& key) {
    using E = decltype(tag);
    test::writeBytes(dir / name, text);
    try {
      readVisibilityPgm((dir / name).string());
      ADD_FAILURE() << name << ": no exception";
    } catch (const E& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expectThrowNaming("broken.yaml", "image: [unclosed\n", ParseError{""}, "YAML");
  expectThrowNaming("noimage.yaml", "resolution: 0.2\norigin: [0, 0, 0]\n", ValidationError{""},
                    "image");
  expectThrowNaming("badres.yaml", "image: v.pgm\nresolution: -1\norigin: [0, 0, 0]\n",
                    ValidationError{""}, "resolution");
  expectThrowNaming("badorigin.yaml", "image: v.pgm\nresolution: 0.2\norigin: [0, 0]\n",
                    ValidationError{""}, "origin");
  expectThrowNaming("badnegate.yaml",
                    "image: v.pgm\nresolution: 0.2\norigin: [0, 0, 0]\nnegate: 2\n",
                    ValidationError{""}, "negate");
  test::writeBytes(dir / "junk.pgm", "not an image");
  expectThrowNaming("junkimage.yaml", "image: junk.pgm\nresolution: 0.2\norigin: [0, 0, 0]\n",
                    ParseError{""}, "junk.pgm");
  EXPECT_THROW(readVisibilityPgm((dir / "missing.yaml").string()), IoError);
  test::writeBytes(dir / "noimg.yaml", "image: nothere.pgm\nresolution: 0.2\norigin: [0, 0, 0]\n");
  EXPECT_THROW(readVisibilityPgm((dir / "noimg.yaml").string()), IoError);
}

}  // namespace
}  // namespace srq::mapping
