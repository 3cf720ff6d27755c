// An independent ROS 2 subscriber: only the ROS 2 message definitions (tests/dds/ros2_idl, its
// own idlc-generated types) and the plain Cyclone C API, none of srq's types or conversions. It
// runs srq-perception-service on the AV2 sample fed by srq-replay and checks what a viewer or
// planner would read from rt/occlusion_risk/grid (grid_map_msgs/GridMap) and
// rt/occlusion_risk/costmap (nav_msgs/OccupancyGrid): geometry against rt/visibility and the
// config, values against the rt/occlusion_risk 32FC1 image (docs/grid_map.md).

#include <dds/dds.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "dds/process_utils.hpp"
#include "dds/test_utils.hpp"
#include "ros2_msgs.h"

namespace {

using namespace std::chrono_literals;

const std::string kRecording = std::string(SRQ_DATA_DIR) + "/samples/av2_7fab2350/recording.yaml";
const std::string kSrqYaml = std::string(SRQ_SOURCE_DIR) + "/services/config/srq.yaml";
constexpr double kFullScaleRisk = 10.0;  // costmap_full_scale_risk in the config below

std::int64_t stampKey(const builtin_interfaces_msg_dds__Time_& t) {
  return std::int64_t{t.sec} * 1000000000 + t.nanosec;
}

struct Grid {  // nav_msgs/OccupancyGrid, copied
  float resolution = 0;
  std::uint32_t width = 0, height = 0;
  double origin_x = 0, origin_y = 0, qw = 0;
  std::string frame_id;
  std::vector<std::int8_t> data;
};
struct Image {  // sensor_msgs/Image 32FC1, copied
  std::uint32_t width = 0, height = 0, step = 0;
  std::string encoding;
  std::vector<std::uint8_t> data;
  float at(std::uint32_t row, std::uint32_t col) const {
    float v = 0;
    std::memcpy(&v, data.data() + std::size_t{row} * step + std::size_t{col} * 4, 4);
    return v;
  }
};
struct Layer {
  std::vector<std::string> labels;
  std::vector<std::uint32_t> sizes, strides;
  std::uint32_t data_offset = 0;
  std::vector<float> data;
};
struct GridMap {  // grid_map_msgs/GridMap, copied
  std::string frame_id;
  double resolution = 0, length_x = 0, length_y = 0, cx = 0, cy = 0, qw = 0;
  std::vector<std::string> layers, basic_layers;
  std::vector<Layer> data;
  std::uint16_t outer = 0, inner = 0;
  const Layer* layer(const std::string& name) const {
    for (std::size_t i = 0; i < layers.size(); ++i) {
      if (layers[i] == name) {
        return &data[i];
      }
    }
    return nullptr;
  }
};

Grid copyGrid(const nav_msgs_msg_dds__OccupancyGrid_& m) {
  Grid g;
  g.resolution = m.info.resolution;
  g.width = m.info.width;
  g.height = m.info.height;
  g.origin_x = m.info.origin.position.x;
  g.origin_y = m.info.origin.position.y;
  g.qw = m.info.origin.orientation.w;
  g.frame_id = m.header.frame_id;
  g.data.assign(m.data._buffer, m.data._buffer + m.data._length);
  return g;
}
Image copyImage(const sensor_msgs_msg_dds__Image_& m) {
  Image i;
  i.width = m.width;
  i.height = m.height;
  i.step = m.step;
  i.encoding = m.encoding;
  i.data.assign(m.data._buffer, m.data._buffer + m.data._length);
  return i;
}
GridMap copyGridMap(const grid_map_msgs_msg_dds__GridMap_& m) {
  GridMap g;
  g.frame_id = m.header.frame_id;
  g.resolution = m.info.resolution;
  g.length_x = m.info.length_x;
  g.length_y = m.info.length_y;
  g.cx = m.info.pose.position.x;
  g.cy = m.info.pose.position.y;
  g.qw = m.info.pose.orientation.w;
  for (std::uint32_t i = 0; i < m.layers._length; ++i) {
    g.layers.emplace_back(m.layers._buffer[i]);
  }
  for (std::uint32_t i = 0; i < m.basic_layers._length; ++i) {
    g.basic_layers.emplace_back(m.basic_layers._buffer[i]);
  }
  for (std::uint32_t i = 0; i < m.data._length; ++i) {
    const std_msgs_msg_dds__Float32MultiArray_& a = m.data._buffer[i];
    Layer l;
    for (std::uint32_t d = 0; d < a.layout.dim._length; ++d) {
      l.labels.emplace_back(a.layout.dim._buffer[d].label);
      l.sizes.push_back(a.layout.dim._buffer[d].size);
      l.strides.push_back(a.layout.dim._buffer[d].stride);
    }
    l.data_offset = a.layout.data_offset;
    l.data.assign(a.data._buffer, a.data._buffer + a.data._length);
    g.data.push_back(std::move(l));
  }
  g.outer = m.outer_start_index;
  g.inner = m.inner_start_index;
  return g;
}

/// One reader on the plain C API: RELIABLE, KEEP_LAST 10, XCDR1, the test's partition.
class RawReader {
 public:
  RawReader(dds_entity_t participant, const dds_topic_descriptor_t* desc, const char* topic,
            const std::string& partition)
      : topic_(dds_create_topic(participant, desc, topic, nullptr, nullptr)) {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
    const dds_data_representation_id_t repr = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(q, 1, &repr);
    dds_qset_partition1(q, partition.c_str());
    reader_ = dds_create_reader(participant, topic_, q, nullptr);
    dds_delete_qos(q);
  }
  bool ok() const { return topic_ > 0 && reader_ > 0; }
  template <typename T, typename F>
  void take(F&& f) {
    std::array<void*, 4> samples{};
    std::array<dds_sample_info_t, 4> infos{};
    for (;;) {
      const dds_return_t n = dds_take(reader_, samples.data(), infos.data(), 4, 4);
      if (n <= 0) {
        return;
      }
      for (dds_return_t i = 0; i < n; ++i) {
        const auto j = static_cast<std::size_t>(i);
        if (infos[j].valid_data) {
          f(*static_cast<const T*>(samples[j]));
        }
      }
      dds_return_loan(reader_, samples.data(), n);
    }
  }

 private:
  dds_entity_t topic_ = 0;
  dds_entity_t reader_ = 0;
};

TEST(Ros2Subscriber, GridMapAndCostmapArePlaceableAndMatchTheRiskImage) {
  srq::dds::test::useLoopbackConfig();
  const std::uint32_t domain = srq::dds::test::testDomain(60, 40);
  const std::string partition = srq::dds::test::uniquePartition("ros2_subscriber");
  const auto dir = std::filesystem::temp_directory_path() /
                   ("srq_dds_ros2_subscriber_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string config = (dir / "service.yaml").string();
  std::ofstream(config) << "srq_config: " << kSrqYaml << "\n"
                        << "dds:\n  domain_id: " << domain << "\n  partition: " << partition
                        << "\n  ego_wait_s: 5.0\n  publish_heatmap: false\n"
                        << "  costmap_full_scale_risk: " << kFullScaleRisk << "\n"
                        << "scene:\n  recording: " << kRecording << "\n";

  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  ASSERT_GT(participant, 0);
  RawReader r_grid(participant, &grid_map_msgs_msg_dds__GridMap__desc, "rt/occlusion_risk/grid",
                   partition);
  RawReader r_cost(participant, &nav_msgs_msg_dds__OccupancyGrid__desc, "rt/occlusion_risk/costmap",
                   partition);
  RawReader r_vis(participant, &nav_msgs_msg_dds__OccupancyGrid__desc, "rt/visibility", partition);
  RawReader r_risk(participant, &sensor_msgs_msg_dds__Image__desc, "rt/occlusion_risk", partition);
  ASSERT_TRUE(r_grid.ok() && r_cost.ok() && r_vis.ok() && r_risk.ok());

  srq::dds::test::ChildProcess perception({SRQ_PERCEPTION_BIN, "--config", config},
                                          (dir / "perception.log").string());
  srq::dds::test::ChildProcess replay({SRQ_REPLAY_BIN, "--recording", kRecording, "--rate", "5",
                                       "--domain-id", std::to_string(domain), "--partition",
                                       partition, "--wait-readers", "1", "--wait-timeout", "120"},
                                      (dir / "replay.log").string());

  std::map<std::int64_t, GridMap> grids;
  std::map<std::int64_t, Grid> costs;
  std::map<std::int64_t, Grid> vis;
  std::map<std::int64_t, Image> risks;
  auto complete = [&] {
    return std::ranges::any_of(grids, [&](const auto& kv) {
      return costs.contains(kv.first) && vis.contains(kv.first) && risks.contains(kv.first);
    });
  };
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  // Both frames, or what came when the replay has ended (a best-effort cloud may be lost).
  while (std::chrono::steady_clock::now() < deadline && !(grids.size() >= 2 && complete())) {
    if (!replay.running() && complete()) {
      break;
    }
    std::this_thread::sleep_for(50ms);
    r_grid.take<grid_map_msgs_msg_dds__GridMap_>(
        [&](const auto& m) { grids[stampKey(m.header.stamp)] = copyGridMap(m); });
    r_cost.take<nav_msgs_msg_dds__OccupancyGrid_>(
        [&](const auto& m) { costs[stampKey(m.header.stamp)] = copyGrid(m); });
    r_vis.take<nav_msgs_msg_dds__OccupancyGrid_>(
        [&](const auto& m) { vis[stampKey(m.header.stamp)] = copyGrid(m); });
    r_risk.take<sensor_msgs_msg_dds__Image_>(
        [&](const auto& m) { risks[stampKey(m.header.stamp)] = copyImage(m); });
  }
  ASSERT_TRUE(complete()) << "grids " << grids.size() << ", costmaps " << costs.size()
                          << ", visibility " << vis.size() << ", risk " << risks.size() << "\n"
                          << perception.log() << replay.log();

  int checked = 0;
  for (const auto& [stamp, gm] : grids) {
    if (!costs.contains(stamp) || !vis.contains(stamp) || !risks.contains(stamp)) {
      continue;
    }
    SCOPED_TRACE("frame " + std::to_string(stamp));
    ++checked;
    const Grid& v = vis.at(stamp);
    const Grid& c = costs.at(stamp);
    const Image& img = risks.at(stamp);
    // srq.yaml mapping.visibility: 100 m x 100 m at 0.2 m -> 500 x 500 cells.
    ASSERT_EQ(v.width, 500U);
    ASSERT_EQ(v.height, 500U);
    EXPECT_FLOAT_EQ(v.resolution, 0.2F);
    ASSERT_EQ(img.encoding, "32FC1");
    ASSERT_EQ(img.width, v.width);
    ASSERT_EQ(img.height, v.height);
    const std::uint32_t w = v.width;
    const std::uint32_t h = v.height;

    // GridMap geometry: centre = the raster's corner + half its size, same resolution, frame map.
    EXPECT_EQ(gm.frame_id, "map");
    EXPECT_NEAR(gm.resolution, 0.2, 1e-6);
    EXPECT_NEAR(gm.length_x, 100.0, 1e-4);
    EXPECT_NEAR(gm.length_y, 100.0, 1e-4);
    EXPECT_NEAR(gm.cx, v.origin_x + 0.5 * w * v.resolution, 1e-3);
    EXPECT_NEAR(gm.cy, v.origin_y + 0.5 * h * v.resolution, 1e-3);
    EXPECT_DOUBLE_EQ(gm.qw, 1.0);
    EXPECT_EQ(gm.outer, 0);
    EXPECT_EQ(gm.inner, 0);
    EXPECT_TRUE(gm.basic_layers.empty());
    const Layer* risk = gm.layer("risk");
    const Layer* visible = gm.layer("visibility");
    const Layer* occupied = gm.layer("occupied");
    ASSERT_TRUE(risk && visible && occupied);
    for (const Layer* l : {risk, visible, occupied}) {
      ASSERT_EQ(l->labels, (std::vector<std::string>{"column_index", "row_index"}));
      EXPECT_EQ(l->sizes, (std::vector<std::uint32_t>{h, w}));  // columns along y, rows along x
      EXPECT_EQ(l->strides, (std::vector<std::uint32_t>{w * h, w}));
      EXPECT_EQ(l->data_offset, 0U);
      ASSERT_EQ(l->data.size(), std::size_t{w} * h);
    }

    // Values, cell by cell through positions: grid_map index (r, c) is at centre + length / 2 -
    // (index + 0.5) resolution; the image shows raster column x at image column x and raster row
    // y at image row h - 1 - y; the OccupancyGrids are row-major from the corner.
    std::size_t risky = 0;
    std::size_t mismatches = 0;
    for (std::uint32_t r = 0; r < w; ++r) {
      for (std::uint32_t col = 0; col < h; ++col) {
        const double px = gm.cx + 0.5 * gm.length_x - (r + 0.5) * gm.resolution;
        const double py = gm.cy + 0.5 * gm.length_y - (col + 0.5) * gm.resolution;
        const auto x = static_cast<std::uint32_t>(std::floor((px - v.origin_x) / v.resolution));
        const auto y = static_cast<std::uint32_t>(std::floor((py - v.origin_y) / v.resolution));
        const std::size_t k = std::size_t{col} * w + r;  // column-major
        const float want_risk = img.at(h - 1 - y, x);
        const std::int8_t vis_cell = v.data[std::size_t{y} * w + x];
        const std::int8_t cost = c.data[std::size_t{y} * w + x];
        int want_cost = 0;
        if (want_risk > 0.0F) {
          want_cost =
              std::min(100, static_cast<int>(std::ceil(100.0 * want_risk / kFullScaleRisk)));
          want_cost = std::max(want_cost, 1);
          ++risky;
        } else {
          want_cost = vis_cell == -1 ? -1 : 0;
        }
        const bool ok = risk->data[k] == want_risk &&
                        visible->data[k] == (vis_cell == 0 ? 1.0F : 0.0F) &&
                        occupied->data[k] == (vis_cell == 100 ? 1.0F : 0.0F) && cost == want_cost;
        if (!ok && mismatches++ < 5) {
          ADD_FAILURE() << "cell (" << x << ", " << y << "): grid risk " << risk->data[k]
                        << " image " << want_risk << ", visibility " << visible->data[k]
                        << " occupied " << occupied->data[k] << " vs " << int{vis_cell} << ", cost "
                        << int{cost} << " want " << want_cost;
        }
      }
    }
    EXPECT_EQ(mismatches, 0U);
    EXPECT_GT(risky, 0U) << "the sample route passes occlusion: some risk is expected";

    // Costmap geometry: that of rt/visibility.
    EXPECT_EQ(c.width, w);
    EXPECT_EQ(c.height, h);
    EXPECT_FLOAT_EQ(c.resolution, v.resolution);
    EXPECT_DOUBLE_EQ(c.origin_x, v.origin_x);
    EXPECT_DOUBLE_EQ(c.origin_y, v.origin_y);
    EXPECT_DOUBLE_EQ(c.qw, 1.0);
    EXPECT_EQ(c.frame_id, "map");
  }
  EXPECT_GE(checked, 1);
  EXPECT_TRUE(replay.waitExit(30s)) << replay.log();
  EXPECT_EQ(perception.terminate(SIGTERM, 20s), 0) << perception.log();
  dds_delete(participant);
  if (!::testing::Test::HasFailure()) {
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
