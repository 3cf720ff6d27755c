// The DDS message boundary: raw CDR bytes -> Cyclone's normalisation (the bounds checks a
// received sample goes through before anything reads it) -> the generated struct -> srq's
// validated conversion (services/dds/convert*.hpp). Input: one selector byte (bits 0-2: message
// type, bit 3: byte-swapped sender), then the XCDR1 payload without the 4-byte encapsulation
// header (Cyclone strips it before normalising).
// SRQ_FUZZ_WRITE_SEEDS=DIR fuzz_dds_message writes the seed corpus to DIR and exits.
#include <dds/ddsi/ddsi_cdrstream.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <vector>

#include "fuzz_utils.hpp"
#include "srq/services/dds/convert.hpp"
#include "srq/services/dds/convert_planning.hpp"
#include "srq/services/dds/types.hpp"

namespace {

namespace msg = srq::dds::msg;

constexpr std::uint32_t kXcdr1 = 1;  // CDR_ENC_VERSION_1: what final types are sent as

template <typename T, typename F>
void decodeAndConvert(const std::uint8_t* bytes, std::size_t size, bool bswap, F&& convert) {
  if (size > std::numeric_limits<std::uint32_t>::max()) {
    return;
  }
  const dds_topic_descriptor_t& desc = srq::dds::TopicTraits<T>::descriptor();
  // A buffer of exactly `size` bytes, so ASan sees any read past the received sample (one byte
  // for an empty payload: normalisation wants a non-null pointer).
  std::vector<char> buf(std::max<std::size_t>(size, 1), '\0');
  std::copy(bytes, bytes + size, buf.begin());
  const auto n = static_cast<std::uint32_t>(size);
  std::uint32_t offset = 0;
  if (dds_stream_normalize_data(buf.data(), &offset, n, bswap, kXcdr1, desc.m_ops) == nullptr) {
    return;  // Cyclone drops such a sample before any reader sees it
  }
  T sample{};  // zeroed: dds_stream_read allocates the sequences and strings it fills
  dds_istream_t is;
  dds_istream_init(&is, n, buf.data(), kXcdr1);
  dds_stream_read(&is, reinterpret_cast<char*>(&sample), desc.m_ops);
  dds_istream_fini(&is);
  srq::fuzz::expectCleanRejection([&] { convert(sample); });
  dds_stream_free_sample(&sample, desc.m_ops);
}

// ---- seeds: one valid message of each received type, serialised by Cyclone as a writer would
// (XCDR1, host byte order), prefixed with the selector byte.

template <typename T>
void writeSeed(const std::string& dir, const std::string& name, std::uint8_t selector,
               const T& sample) {
  const dds_topic_descriptor_t& desc = srq::dds::TopicTraits<T>::descriptor();
  dds_ostream_t os;
  dds_ostream_init(&os, 0, kXcdr1);
  dds_stream_write(&os, reinterpret_cast<const char*>(&sample), desc.m_ops);
  std::ofstream out(dir + "/" + name, std::ios::binary);
  out.put(static_cast<char>(selector));
  out.write(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
}

srq::dds::HeaderValue header(const char* frame) { return {1700000000.25, frame}; }

void writeSeeds(const std::string& dir) {
  using namespace srq::dds;  // NOLINT(google-build-using-namespace): a seed table

  PointCloud2Message pc;
  pc.header = header("lidar");
  pc.width = 3;
  pc.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"intensity", 12, 7, 1}};
  pc.point_step = 16;
  pc.row_step = 48;
  const std::array<float, 12> pts = {1, 2, 3, 0.5F, -4, 5, 0.25F, 1, 10, -2, 1, 0};
  pc.data.resize(sizeof(pts));
  std::memcpy(pc.data.data(), pts.data(), sizeof(pts));
  writeSeed(dir, "pointcloud2", 0, pc.view());

  EgoStateMessage ego;
  ego.header = header("map");
  ego.x_m = 5223.8;
  ego.y_m = 2385.4;
  ego.z_m = 69.1;
  ego.qz = -0.279;
  ego.qw = 0.96;
  ego.speed_mps = 3.5;
  ego.acceleration_mps2 = 0.2;
  writeSeed(dir, "ego_state", 1, ego.view());

  ImageMessage img;
  img.header = header("map");
  img.width = 4;
  img.height = 3;
  img.encoding = "32FC1";
  img.step = 16;
  img.data.assign(48, 0);
  img.data[5] = 0x3f;
  writeSeed(dir, "risk_image", 2, img.view());
  ImageMessage rgb;
  rgb.header = header("map");
  rgb.width = 2;
  rgb.height = 2;
  rgb.encoding = "rgb8";
  rgb.step = 6;
  rgb.data.assign(12, 200);
  writeSeed(dir, "rgb_image", 2, rgb.view());

  OccupancyGridMessage grid;
  grid.header = header("map");
  grid.resolution_m = 0.5F;
  grid.width = 4;
  grid.height = 3;
  grid.origin_x_m = -1.0;
  grid.origin_y_m = -0.5;
  grid.data = {-1, 0, 100, 0, 19, 20, 64, 65, -1, -1, 0, 100};
  writeSeed(dir, "occupancy_grid", 3, grid.view());

  SpeedLimitsMessage limits;
  limits.header = header("map");
  limits.ego_s_m = 2.0;
  limits.limits = {{0.0, 20.0, 13.89, "road", 0.0},
                   {20.0, 40.0, 8.0, "road", 0.0},
                   {12.0, 18.0, 4.0, "occlusion", 0.3},
                   {30.0, 30.0, 0.0, "stop", 0.0}};
  writeSeed(dir, "speed_limits", 4, limits.view());

  SpeedProfileMessage profile;
  profile.header = header("map");
  profile.t_s = {0.0, 0.1, 0.2};
  profile.s_m = {0.0, 0.5, 1.0};
  profile.v_mps = {5.0, 5.0, 5.0};
  profile.a_mps2 = {0.0, 0.0, 0.0};
  profile.j_mps3 = {0.0, 0.0, 0.0};
  profile.termination = "converged";
  profile.iterations = 12;
  profile.usable = true;
  profile.status = "ok";
  writeSeed(dir, "speed_profile", 5, profile.view());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  if (const char* dir = std::getenv("SRQ_FUZZ_WRITE_SEEDS")) {
    writeSeeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  const unsigned selector = data[0];
  const bool bswap = (selector & 8U) != 0;
  const std::uint8_t* payload = data + 1;
  const std::size_t n = size - 1;
  switch (selector & 7U) {
    case 0:
      decodeAndConvert<msg::PointCloud2>(
          payload, n, bswap, [](const msg::PointCloud2& m) { (void)srq::dds::fromPointCloud2(m); });
      break;
    case 1:
      decodeAndConvert<msg::EgoState>(payload, n, bswap, [](const msg::EgoState& m) {
        (void)srq::dds::fromEgoState(m).toRiskEgo();
      });
      break;
    case 2:
      decodeAndConvert<msg::Image>(payload, n, bswap, [](const msg::Image& m) {
        srq::dds::validateImage(m);
        srq::GridGeometry g;
        g.resolution_m = 0.5;
        g.width = 4;
        g.height = 3;
        srq::fuzz::expectCleanRejection([&] { (void)srq::dds::fromRiskImage(m, g); });
        // The geometry the image claims (bounded: validateImage checked the data size).
        g.width = static_cast<int>(std::min<std::uint32_t>(m.width, 1U << 20));
        g.height = static_cast<int>(std::min<std::uint32_t>(m.height, 1U << 20));
        (void)srq::dds::fromRiskImage(m, g);
      });
      break;
    case 3:
      decodeAndConvert<msg::OccupancyGrid>(payload, n, bswap, [](const msg::OccupancyGrid& m) {
        (void)srq::dds::geometryOf(m);
        (void)srq::dds::fromOccupancyGrid(m);
      });
      break;
    case 4:
      decodeAndConvert<msg::SpeedLimits>(payload, n, bswap, [](const msg::SpeedLimits& m) {
        const auto limits = srq::dds::fromSpeedLimits(m);
        (void)limits;
      });
      break;
    case 5:
      decodeAndConvert<msg::SpeedProfile>(payload, n, bswap, [](const msg::SpeedProfile& m) {
        (void)srq::dds::fromSpeedProfile(m);
      });
      break;
    default:
      break;
  }
  return 0;
}
