#pragma once
// A rosbag2 bag: a folder with metadata.yaml and its storage files (sqlite3 .db3 or .mcap), or
// one storage file by itself. BagReader merges the files' topics and counts (`srq bag info`);
// BagWriter writes a folder ros2 bag play, RViz and Foxglove open: the storage file
// <folder name>_0.<ext> plus a Humble metadata.yaml (version 5).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "srq/services/bag/storage.hpp"

namespace srq::bag {

struct BagInfo {
  std::string path;                ///< as given
  std::string storage;             ///< "sqlite3" | "mcap"
  std::vector<std::string> files;  ///< resolved storage files
  std::vector<TopicInfo> topics;   ///< merged over files, counts summed
  std::uint64_t message_count = 0;
  std::int64_t start_ns = 0;  ///< [ns] earliest message (0 when empty)
  std::int64_t end_ns = 0;    ///< [ns] latest
  std::int64_t durationNs() const { return message_count == 0 ? 0 : end_ns - start_ns; }
  /// The topic named `name`, or nullptr.
  const TopicInfo* topic(const std::string& name) const;
};

/// Opens every storage file of the bag at `path` (a folder with metadata.yaml, a folder with one
/// .db3/.mcap file, or such a file). @throws IoError / ParseError naming the file.
class BagReader {
 public:
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;
  BagReader(BagReader&&) = delete;
  BagReader& operator=(BagReader&&) = delete;

  const BagInfo& info() const { return info_; }
  /// Every message of the named topics, file by file in storage order; the callback gets the
  /// topic's index in info().topics.
  void readMessages(const std::vector<std::string>& topics, const MessageCallback& cb);

 private:
  BagInfo info_;
  std::vector<std::unique_ptr<StorageReader>> readers_;
};

/// `ros2 bag info`-style text of a bag.
std::string formatBagInfo(const BagInfo& info);

/// The offered_qos_profiles YAML rosbag2 stores for a RELIABLE topic with the given durability
/// (TRANSIENT_LOCAL when latched, else VOLATILE).
std::string qosProfileYaml(bool latched);

class BagWriter {
 public:
  /// Creates `folder` (it must not exist yet) with storage "sqlite3" or "mcap".
  /// @throws IoError / InvalidArgument naming the folder.
  BagWriter(const std::string& folder, const std::string& storage,
            McapCompression compression = McapCompression::kNone);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;
  BagWriter(BagWriter&&) = delete;
  BagWriter& operator=(BagWriter&&) = delete;

  /// Adds a topic (type "pkg/msg/Name", definition: its ros2msg text, message_definitions.hpp).
  std::size_t addTopic(const std::string& name, const std::string& type, bool latched,
                       const std::string& definition);
  void write(std::size_t topic, std::int64_t timestamp_ns, std::span<const std::uint8_t> data);
  /// Writes metadata.yaml and completes the storage file (also done by the destructor if not
  /// called; errors then only go to stderr).
  void close();
  const std::string& folder() const { return folder_; }

 private:
  std::string folder_;
  std::string file_name_;
  std::string storage_;
  std::unique_ptr<StorageWriter> writer_;
  std::vector<TopicInfo> topics_;
  std::uint64_t messages_ = 0;
  std::int64_t start_ns_ = 0;
  std::int64_t end_ns_ = 0;
  bool closed_ = false;
};

/// Humble metadata.yaml (version 5) for a bag of one file.
std::string metadataYaml(const BagInfo& info);

}  // namespace srq::bag
