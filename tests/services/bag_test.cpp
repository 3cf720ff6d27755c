// ROS 2 bags: the real rosbag2 files of data/rosbag2/ read exactly as their metadata.yaml says,
// bags srq writes read back message for message, bad bags fail with one error naming the file,
// PointCloud2 decoding follows the declared fields, and a folder recording written as a bag
// processes to the same frames.csv.
#include "srq/services/bag/bag.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "srq/base/errors.hpp"
#include "srq/services/bag/bag_recording.hpp"
#include "srq/services/bag/cdr.hpp"
#include "srq/services/bag/message_definitions.hpp"
#include "srq/services/bag/pointcloud2.hpp"
#include "srq/services/bag/ros_messages.hpp"
#include "srq/services/bag/storage.hpp"
#include "srq/services/recording.hpp"

namespace srq::bag {
namespace {
namespace fs = std::filesystem;

const std::string kData = SRQ_DATA_DIR;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("srq_bag_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void expectMatchesMetadata(const std::string& file, const std::string& metadata) {
  const YAML::Node m = YAML::LoadFile(metadata)["rosbag2_bagfile_information"];
  const BagReader reader(file);
  const BagInfo& info = reader.info();
  EXPECT_EQ(info.storage, m["storage_identifier"].as<std::string>());
  EXPECT_EQ(info.message_count, m["message_count"].as<std::uint64_t>());
  EXPECT_EQ(info.start_ns, m["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>());
  EXPECT_EQ(info.durationNs(), m["duration"]["nanoseconds"].as<std::int64_t>());
  const YAML::Node topics = m["topics_with_message_count"];
  ASSERT_EQ(info.topics.size(), topics.size());
  for (const auto& t : topics) {
    const auto name = t["topic_metadata"]["name"].as<std::string>();
    const TopicInfo* got = info.topic(name);
    ASSERT_NE(got, nullptr) << name;
    EXPECT_EQ(got->type, t["topic_metadata"]["type"].as<std::string>());
    EXPECT_EQ(got->serialization_format,
              t["topic_metadata"]["serialization_format"].as<std::string>());
    EXPECT_EQ(got->offered_qos_profiles,
              t["topic_metadata"]["offered_qos_profiles"].as<std::string>());
    EXPECT_EQ(got->message_count, t["message_count"].as<std::uint64_t>());
  }
}

TEST(RealBags, SqliteMatchesItsMetadata) {
  expectMatchesMetadata(kData + "/rosbag2/cdr_test_0.db3",
                        kData + "/rosbag2/cdr_test_0.db3.metadata.yaml");
}

TEST(RealBags, McapMatchesItsMetadata) {
  expectMatchesMetadata(kData + "/rosbag2/cdr_test_0.mcap",
                        kData + "/rosbag2/cdr_test_0.mcap.metadata.yaml");
}

TEST(RealBags, BothStoragesHoldTheSameMessages) {
  // rosbag2 wrote the same 7 messages into both: same bytes, same timestamps.
  std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> a;
  std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> b;
  BagReader ra(kData + "/rosbag2/cdr_test_0.db3");
  BagReader rb(kData + "/rosbag2/cdr_test_0.mcap");
  ra.readMessages({"/test_topic", "/array_topic"},
                  [&](std::size_t, std::int64_t t, std::span<const std::uint8_t> d) {
                    a.emplace_back(t, std::vector<std::uint8_t>(d.begin(), d.end()));
                  });
  rb.readMessages({"/test_topic", "/array_topic"},
                  [&](std::size_t, std::int64_t t, std::span<const std::uint8_t> d) {
                    b.emplace_back(t, std::vector<std::uint8_t>(d.begin(), d.end()));
                  });
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  ASSERT_EQ(a.size(), 7U);
  EXPECT_EQ(a, b);
  // test_msgs/BasicTypes starts with bool, byte, char: little-endian CDR header 00 01 00 00.
  EXPECT_EQ(a[0].second[1], 0x01);
}

// ---- bags srq writes -------------------------------------------------------------------------

void roundTrip(const std::string& storage, McapCompression comp, const std::string& name) {
  const fs::path dir = tempDir(name) / "bag";
  Odometry odom;
  odom.header = RosHeader::fromNs(1'700'000'000'123'456'789LL, "map");
  odom.child_frame_id = "base_link";
  odom.pose.translation() = Eigen::Vector3d(1.5, -2.25, 0.125);
  odom.pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  odom.pose_covariance[7] = 0.5;
  odom.linear_mps = Eigen::Vector3d(3.0, 0.5, 0.0);
  odom.angular_radps = Eigen::Vector3d(0.0, 0.0, 0.1);
  srq::PointCloud cloud;
  for (int i = 0; i < 1000; ++i) {
    cloud.xyz.emplace_back(static_cast<float>(i) * 0.5F, -static_cast<float>(i), 1.0F);
    cloud.intensity.push_back(static_cast<float>(i % 7));
  }
  const PointCloud2 pc = encodePointCloud(cloud, RosHeader::fromNs(42, "lidar"));
  {
    BagWriter w(dir.string(), storage, comp);
    const auto t_odom = w.addTopic("/odom", "nav_msgs/msg/Odometry", false,
                                   messageDefinition("nav_msgs/msg/Odometry"));
    const auto t_pc = w.addTopic("/points", "sensor_msgs/msg/PointCloud2", true,
                                 messageDefinition("sensor_msgs/msg/PointCloud2"));
    for (int k = 0; k < 3; ++k) {
      w.write(t_odom, 100 + k, encode(odom));
      w.write(t_pc, 200 + k, encode(pc));
    }
    w.close();
  }
  BagReader r(dir.string());
  EXPECT_EQ(r.info().storage, storage);
  EXPECT_EQ(r.info().message_count, 6U);
  EXPECT_EQ(r.info().start_ns, 100);
  EXPECT_EQ(r.info().end_ns, 202);
  ASSERT_NE(r.info().topic("/points"), nullptr);
  EXPECT_EQ(r.info().topic("/points")->message_count, 3U);
  EXPECT_EQ(r.info().topic("/points")->offered_qos_profiles, qosProfileYaml(true));
  // metadata.yaml agrees with the storage.
  expectMatchesMetadata(dir.string(), (dir / "metadata.yaml").string());
  int n = 0;
  r.readMessages({"/odom", "/points"},
                 [&](std::size_t k, std::int64_t t, std::span<const std::uint8_t> d) {
                   ++n;
                   if (r.info().topics[k].name == "/odom") {
                     EXPECT_GE(t, 100);
                     const Odometry o = decodeOdometry(d, "odom");
                     EXPECT_EQ(o.header.sec, odom.header.sec);
                     EXPECT_EQ(o.header.nanosec, 123456789U);
                     EXPECT_EQ(o.header.frame_id, "map");
                     EXPECT_EQ(o.child_frame_id, "base_link");
                     EXPECT_TRUE(o.pose.isApprox(odom.pose, 1e-15));
                     EXPECT_EQ(o.pose_covariance, odom.pose_covariance);
                     EXPECT_EQ(o.linear_mps, odom.linear_mps);
                     EXPECT_EQ(o.angular_radps, odom.angular_radps);
                   } else {
                     const PointCloud2 m = decodePointCloud2Message(d, "points");
                     EXPECT_EQ(m.header.frame_id, "lidar");
                     EXPECT_EQ(m.width, 1000U);
                     EXPECT_EQ(m.point_step, 16U);
                     EXPECT_EQ(m.fields.size(), 4U);
                     EXPECT_EQ(m.data, pc.data);
                     const DecodedCloud c = decodePointCloud(m, "points");
                     EXPECT_EQ(c.cloud.xyz, cloud.xyz);
                     EXPECT_EQ(c.cloud.intensity, cloud.intensity);
                   }
                 });
  EXPECT_EQ(n, 6);
}

TEST(WrittenBags, SqliteRoundTrips) { roundTrip("sqlite3", McapCompression::kNone, "sqlite"); }
TEST(WrittenBags, McapRoundTrips) { roundTrip("mcap", McapCompression::kNone, "mcap"); }
TEST(WrittenBags, McapZstdRoundTrips) { roundTrip("mcap", McapCompression::kZstd, "zstd"); }
TEST(WrittenBags, McapLz4RoundTrips) { roundTrip("mcap", McapCompression::kLz4, "lz4"); }

TEST(WrittenBags, SqliteHasTheHumbleSchema) {
  roundTrip("sqlite3", McapCompression::kNone, "schema");
  const fs::path db = fs::temp_directory_path() / "srq_bag_test_schema" / "bag" / "bag_0.db3";
  ASSERT_TRUE(fs::exists(db));
  const std::string out = (fs::temp_directory_path() / "srq_bag_test_schema" / "s.txt").string();
  ASSERT_EQ(std::system(("sqlite3 " + db.string() + " .schema > " + out).c_str()), 0);
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string schema = ss.str();
  EXPECT_NE(schema.find("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT "
                        "NOT NULL);"),
            std::string::npos);
  EXPECT_NE(schema.find("CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT "
                        "NOT NULL,serialization_format TEXT NOT NULL,offered_qos_profiles TEXT "
                        "NOT NULL);"),
            std::string::npos);
  EXPECT_NE(schema.find("CREATE INDEX timestamp_idx ON messages (timestamp ASC);"),
            std::string::npos);
}

// ---- bad bags --------------------------------------------------------------------------------

template <typename E>
void expectErrorNaming(const std::string& path) {
  try {
    const BagReader r(path);
    ADD_FAILURE() << path << ": opened without error";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

std::string writeBytes(const fs::path& p, const std::vector<char>& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p.string();
}

std::vector<char> readBytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(BadBags, EmptyFilesFailNamingTheFile) {
  const fs::path d = tempDir("empty");
  expectErrorNaming<ParseError>(writeBytes(d / "e.db3", {}));
  expectErrorNaming<ParseError>(writeBytes(d / "e.mcap", {}));
  fs::create_directories(d / "folder");
  expectErrorNaming<IoError>((d / "folder").string());
}

TEST(BadBags, TruncatedFilesFailNamingTheFile) {
  const fs::path d = tempDir("truncated");
  auto mcap = readBytes(kData + "/rosbag2/cdr_test_0.mcap");
  mcap.resize(mcap.size() / 2);
  expectErrorNaming<ParseError>(writeBytes(d / "t.mcap", mcap));
  auto db = readBytes(kData + "/rosbag2/cdr_test_0.db3");
  db.resize(4096);  // the first page only
  expectErrorNaming<ParseError>(writeBytes(d / "t.db3", db));
}

TEST(BadBags, CorruptFilesFailNamingTheFile) {
  const fs::path d = tempDir("corrupt");
  std::vector<char> junk(8192);
  for (std::size_t i = 0; i < junk.size(); ++i) {
    junk[i] = static_cast<char>((i * 131U + 7U) % 251U);
  }
  expectErrorNaming<ParseError>(writeBytes(d / "c.db3", junk));
  expectErrorNaming<ParseError>(writeBytes(d / "c.mcap", junk));
  // The real MCAP with its chunk record's length (bytes 43..50, after magic and Header) broken.
  auto mcap = readBytes(kData + "/rosbag2/cdr_test_0.mcap");
  ASSERT_EQ(mcap[42], 0x06);  // Chunk opcode
  mcap[49] = 0x7F;
  expectErrorNaming<ParseError>(writeBytes(d / "length.mcap", mcap));
  // An MCAP srq wrote (chunk CRCs set) with one message byte flipped: the CRC catches it.
  roundTrip("mcap", McapCompression::kNone, "crc");
  const fs::path written = fs::temp_directory_path() / "srq_bag_test_crc" / "bag" / "bag_0.mcap";
  auto flipped = readBytes(written.string());
  flipped[flipped.size() / 3] = static_cast<char>(flipped[flipped.size() / 3] ^ 0x5A);
  expectErrorNaming<ParseError>(writeBytes(d / "flip.mcap", flipped));
}

TEST(Cdr, TruncatedMessageFailsWithOffset) {
  const std::vector<std::uint8_t> good = encode(Odometry{});
  const std::vector<std::uint8_t> cut(good.begin(), good.begin() + 40);
  try {
    (void)decodeOdometry(cut, "bag.db3: /odom message 3");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("bag.db3: /odom message 3"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
  const std::vector<std::uint8_t> no_header = {0x00};
  EXPECT_THROW((void)decodeOdometry(no_header, "x"), ParseError);
}

TEST(Cdr, BigEndianEncapsulationReads) {
  // 00 00 = CDR big endian: uint32 0x01020304 then float64 1.5 aligned to 8.
  const std::vector<std::uint8_t> be = {0x00, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04, 0x00, 0x00,
                                        0x00, 0x00, 0x3F, 0xF8, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};
  CdrReader r(be, "be");
  EXPECT_TRUE(r.bigEndian());
  EXPECT_EQ(r.u32(), 0x01020304U);
  EXPECT_EQ(r.f64(), 1.5);
  EXPECT_EQ(r.remaining(), 0U);
}

// ---- PointCloud2 decoding --------------------------------------------------------------------

/// A cloud message with the given fields; put(point, field, value) fills the data.
PointCloud2 cloudMessage(std::vector<PointField> fields, std::uint32_t point_step,
                         std::uint32_t width, std::uint32_t height, std::uint32_t row_step,
                         bool big_endian) {
  PointCloud2 m;
  m.fields = std::move(fields);
  m.point_step = point_step;
  m.width = width;
  m.height = height;
  m.row_step = row_step;
  m.is_bigendian = big_endian;
  m.data.assign(static_cast<std::size_t>(row_step) * height, 0xEE);  // padding: junk bytes
  return m;
}

template <typename T>
void put(PointCloud2& m, std::uint32_t row, std::uint32_t col, std::uint32_t offset, T v) {
  std::array<std::uint8_t, sizeof(T)> b{};
  std::memcpy(b.data(), &v, sizeof(T));
  if (m.is_bigendian != (std::endian::native == std::endian::big)) {
    std::reverse(b.begin(), b.end());
  }
  std::memcpy(m.data.data() + static_cast<std::size_t>(row) * static_cast<std::size_t>(m.row_step) +
                  static_cast<std::size_t>(col) * static_cast<std::size_t>(m.point_step) + offset,
              b.data(), sizeof(T));
}

TEST(PointCloud2Decode, Float64FieldsPaddedPointStep) {
  auto m = cloudMessage({{"x", 0, point_field::kFloat64, 1},
                         {"y", 8, point_field::kFloat64, 1},
                         {"z", 16, point_field::kFloat64, 1}},
                        32, 2, 1, 64, false);
  put(m, 0, 0, 0, 1.25);
  put(m, 0, 0, 8, -2.5);
  put(m, 0, 0, 16, 3.0);
  put(m, 0, 1, 0, 100.0);
  put(m, 0, 1, 8, 200.0);
  put(m, 0, 1, 16, -0.5);
  const DecodedCloud c = decodePointCloud(m, "f64");
  ASSERT_EQ(c.cloud.size(), 2U);
  EXPECT_EQ(c.cloud.xyz[0], srq::Point3f(1.25F, -2.5F, 3.0F));
  EXPECT_EQ(c.cloud.xyz[1], srq::Point3f(100.0F, 200.0F, -0.5F));
  EXPECT_FALSE(c.cloud.hasIntensity());
}

TEST(PointCloud2Decode, BigEndianFloat32) {
  auto m = cloudMessage({{"x", 0, point_field::kFloat32, 1},
                         {"y", 4, point_field::kFloat32, 1},
                         {"z", 8, point_field::kFloat32, 1},
                         {"intensity", 12, point_field::kUint16, 1}},
                        14, 1, 1, 14, true);
  put(m, 0, 0, 0, 1.5F);
  put(m, 0, 0, 4, -7.0F);
  put(m, 0, 0, 8, 0.25F);
  put(m, 0, 0, 12, std::uint16_t{513});
  const DecodedCloud c = decodePointCloud(m, "be");
  ASSERT_EQ(c.cloud.size(), 1U);
  EXPECT_EQ(c.cloud.xyz[0], srq::Point3f(1.5F, -7.0F, 0.25F));
  ASSERT_TRUE(c.cloud.hasIntensity());
  EXPECT_EQ(c.cloud.intensity[0], 513.0F);
}

TEST(PointCloud2Decode, FieldsInAnotherOrderAndRowPadding) {
  // z, intensity, y, x; two rows of two points with 8 bytes of padding after each row; one
  // NaN point (organised-cloud padding) dropped and counted.
  auto m = cloudMessage({{"z", 0, point_field::kFloat32, 1},
                         {"intensity", 4, point_field::kFloat32, 1},
                         {"y", 8, point_field::kFloat32, 1},
                         {"x", 12, point_field::kFloat32, 1}},
                        16, 2, 2, 40, false);
  float v = 0.0F;
  for (std::uint32_t r = 0; r < 2; ++r) {
    for (std::uint32_t c = 0; c < 2; ++c, v += 1.0F) {
      put(m, r, c, 12, v);         // x
      put(m, r, c, 8, 10.0F + v);  // y
      put(m, r, c, 0, 20.0F + v);  // z
      put(m, r, c, 4, 30.0F + v);  // intensity
    }
  }
  put(m, 1, 0, 12, std::numeric_limits<float>::quiet_NaN());
  const DecodedCloud c = decodePointCloud(m, "order");
  ASSERT_EQ(c.cloud.size(), 3U);
  EXPECT_EQ(c.dropped_non_finite, 1U);
  EXPECT_EQ(c.cloud.xyz[0], srq::Point3f(0.0F, 10.0F, 20.0F));
  EXPECT_EQ(c.cloud.xyz[1], srq::Point3f(1.0F, 11.0F, 21.0F));
  EXPECT_EQ(c.cloud.xyz[2], srq::Point3f(3.0F, 13.0F, 23.0F));
  EXPECT_EQ(c.cloud.intensity[2], 33.0F);
}

TEST(PointCloud2Decode, BadLayoutsNameTheField) {
  auto m = cloudMessage({{"x", 0, point_field::kFloat32, 1}, {"y", 4, point_field::kFloat32, 1}}, 8,
                        1, 1, 8, false);
  EXPECT_THROW((void)decodePointCloud(m, "noz"), ValidationError);
  auto big = cloudMessage({{"x", 0, point_field::kFloat32, 1},
                           {"y", 4, point_field::kFloat32, 1},
                           {"z", 8, point_field::kFloat64, 1}},
                          12, 1, 1, 12, false);
  try {
    (void)decodePointCloud(big, "cam");
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("(z).offset"), std::string::npos) << e.what();
  }
  auto i16 = cloudMessage({{"x", 0, point_field::kInt16, 1},
                           {"y", 4, point_field::kFloat32, 1},
                           {"z", 8, point_field::kFloat32, 1}},
                          12, 1, 1, 12, false);
  EXPECT_THROW((void)decodePointCloud(i16, "int16 x"), ValidationError);
  auto short_data = cloudMessage({{"x", 0, point_field::kFloat32, 1},
                                  {"y", 4, point_field::kFloat32, 1},
                                  {"z", 8, point_field::kFloat32, 1}},
                                 12, 2, 1, 24, false);
  short_data.data.resize(20);
  EXPECT_THROW((void)decodePointCloud(short_data, "short"), ValidationError);
}

// ---- the sample recording as a bag -----------------------------------------------------------

TEST(RecordingBag, SampleRecordingReadsBackFrameForFrame) {
  const services::Recording folder = services::loadRecording(kData + "/samples/av2_7fab2350");
  for (const char* storage : {"sqlite3", "mcap"}) {
    const fs::path dir = tempDir(std::string("rec_") + storage) / "av2";
    ASSERT_EQ(writeRecordingBag(folder, dir.string(), storage, "zstd"), folder.frames.size());
    BagInputOptions o;
    o.bag = dir.string();
    const services::Recording bag = loadBagRecording(o);
    EXPECT_EQ(bag.name, folder.name);
    EXPECT_EQ(bag.route, folder.route);
    EXPECT_EQ(bag.lane_map.format, folder.lane_map.format);
    EXPECT_EQ(bag.clouds_in_ego_frame, folder.clouds_in_ego_frame);
    EXPECT_TRUE(bag.sensor_pose_ego.isApprox(folder.sensor_pose_ego, 1e-12));
    EXPECT_EQ(bag.ego_center_x_m, folder.ego_center_x_m);
    ASSERT_EQ(bag.frames.size(), folder.frames.size());
    for (std::size_t k = 0; k < bag.frames.size(); ++k) {
      const auto& a = folder.frames[k];
      const auto& b = bag.frames[k];
      EXPECT_NEAR(b.stamp_s, a.stamp_s, 1e-6);
      EXPECT_TRUE(b.ego_pose_map.isApprox(a.ego_pose_map, 1e-12));
      EXPECT_NEAR(b.speed_mps, a.speed_mps, 1e-9);
      EXPECT_NEAR(b.accel_mps2, a.accel_mps2, 1e-6);
      EXPECT_NEAR(b.yaw_rad, a.yaw_rad, 1e-12);
      const srq::PointCloud ca = a.loadCloud();
      const srq::PointCloud cb = b.loadCloud();
      EXPECT_EQ(cb.xyz, ca.xyz);
      EXPECT_EQ(cb.intensity, ca.intensity);
    }
  }
}

TEST(RecordingBag, MissingRouteAndMountingAreConfigErrors) {
  // The real test bag has no clouds; a written bag without its manifest has no lane map.
  const services::Recording folder = services::loadRecording(kData + "/samples/av2_7fab2350");
  const fs::path dir = tempDir("nomanifest") / "av2";
  writeRecordingBag(folder, dir.string(), "sqlite3", "");
  fs::remove(dir / "srq_bag.yaml");
  BagInputOptions o;
  o.bag = dir.string();
  EXPECT_THROW((void)loadBagRecording(o), ConfigError);
  BagInputOptions real;
  real.bag = kData + "/rosbag2/cdr_test_0.db3";
  real.lane_map_file = folder.lane_map.file;
  real.route = folder.route;
  EXPECT_THROW((void)loadBagRecording(real), InputError);  // no PointCloud2 topic
}

#ifdef SRQ_BINARY
std::string run(const std::string& cmd) {
  const int rc = std::system((cmd + " > /dev/null 2>&1").c_str());
  EXPECT_EQ(rc, 0) << cmd;
  return cmd;
}

/// frames.csv without the timing columns (read_ms onwards).
std::vector<std::string> framesWithoutTimes(const fs::path& csv) {
  std::ifstream in(csv);
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::string kept;
    for (int i = 0; i < 12 && std::getline(ss, cell, ','); ++i) {
      kept += cell + ",";
    }
    rows.push_back(kept);
  }
  return rows;
}

TEST(RecordingBag, ProcessingTheBagGivesTheFolderRecordingsFramesCsv) {
  const fs::path d = tempDir("process");
  const std::string srq = SRQ_BINARY;
  const std::string sample = kData + "/samples/av2_7fab2350";
  run(srq + " process --quiet --recording " + sample + " --out " + (d / "folder").string());
  run(srq + " bag write --recording " + sample + " --out " + (d / "bag").string());
  run(srq + " process --quiet --bag " + (d / "bag").string() + " --out " +
      (d / "frombag").string() + " --bag-out " + (d / "outbag").string());
  const auto a = framesWithoutTimes(d / "folder" / "frames.csv");
  const auto b = framesWithoutTimes(d / "frombag" / "frames.csv");
  ASSERT_EQ(a.size(), 3U);  // header + 2 frames
  EXPECT_EQ(a, b);
  // The output bag has every topic, one message per frame (tf_static once).
  const BagReader out((d / "outbag").string());
  for (const char* t : {"/points", "/odom", "/speed_limits", "/speed_profile", "/occlusion_risk",
                        "/occlusion_risk/heatmap", "/visibility"}) {
    ASSERT_NE(out.info().topic(t), nullptr) << t;
    EXPECT_EQ(out.info().topic(t)->message_count, 2U) << t;
  }
  EXPECT_EQ(out.info().topic("/visibility")->type, "nav_msgs/msg/OccupancyGrid");
  EXPECT_EQ(out.info().topic("/occlusion_risk")->type, "sensor_msgs/msg/Image");
}
#endif

// Found by the bag_storage fuzz target: an MCAP chunk of a few hundred zstd bytes claiming
// ~2 GB uncompressed made the reader allocate them before decompressing. A claim beyond what the
// codec can expand its input to is now a ParseError, before any allocation.
TEST(McapStorage, ChunkClaimingMoreThanItsCodecCanExpandIsRejectedBeforeAllocating) {
  const std::string file =
      std::string(SRQ_SOURCE_DIR) + "/tests/fuzz/regressions/bag_mcap_chunk_claim_oom.mcap";
  try {
    (void)openMcapStorage(file);
    ADD_FAILURE() << "no ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("uncompressed bytes from"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bag_mcap_chunk_claim_oom.mcap"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace srq::bag
