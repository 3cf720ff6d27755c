// rosbag2 storage files as `srq process --bag` and `srq bag info` read them: the first byte picks
// the storage (even: sqlite3 .db3, odd: MCAP), the rest is the file. Every message of every topic
// is read, and the types srq reads are decoded (PointCloud2 to points, Odometry, TFMessage).
// Seeds: make_bag_seeds (tests/fuzz/README.md).
#include <cstring>

#include "fuzz_utils.hpp"
#include "srq/services/bag/pointcloud2.hpp"
#include "srq/services/bag/ros_messages.hpp"
#include "srq/services/bag/storage.hpp"

namespace {

void decode(const std::string& type, std::span<const std::uint8_t> cdr) {
  if (type == "sensor_msgs/msg/PointCloud2") {
    const srq::bag::PointCloud2 m = srq::bag::decodePointCloud2Message(cdr, "fuzz cloud");
    (void)srq::bag::decodePointCloud(m, "fuzz cloud");
  } else if (type == "nav_msgs/msg/Odometry") {
    (void)srq::bag::decodeOdometry(cdr, "fuzz odometry");
  } else if (type == "tf2_msgs/msg/TFMessage") {
    (void)srq::bag::decodeTfMessage(cdr, "fuzz tf");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  const bool mcap = (data[0] & 1U) != 0U;
  const std::string file =
      srq::fuzz::writeFile(mcap ? "fuzz.mcap" : "fuzz.db3", srq::fuzz::asView(data + 1, size - 1));
  if (!mcap) {
    // sqlite keeps a journal next to the file when a write was interrupted: none may leak into
    // the next input.
    std::filesystem::remove(file + "-journal");
  }
  srq::fuzz::expectCleanRejection([&] {
    const auto reader = mcap ? srq::bag::openMcapStorage(file) : srq::bag::openSqliteStorage(file);
    const srq::bag::StorageSummary& s = reader->summary();
    const std::vector<bool> wanted(s.topics.size(), true);
    reader->readMessages(wanted, [&](std::size_t topic, std::int64_t, auto cdr) {
      if (topic >= s.topics.size()) {
        std::abort();  // the reader promised an index into its topics
      }
      srq::fuzz::expectCleanRejection([&] { decode(s.topics[topic].type, cdr); });
    });
  });
  return 0;
}
