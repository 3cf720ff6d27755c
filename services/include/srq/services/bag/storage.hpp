#pragma once
// The storage plugins of a rosbag2 bag, behind one interface: one file per storage (a .db3
// sqlite3 database as rosbag2_storage_default_plugins writes it, or an .mcap file as
// rosbag2_storage_mcap writes it). A bag folder (metadata.yaml + files) is bag_reader.hpp /
// bag_writer.hpp; this is one file.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace srq::bag {

/// One topic of a bag (rosbag2 TopicMetadata + its message count).
struct TopicInfo {
  std::string name;  ///< "/points"
  std::string type;  ///< "sensor_msgs/msg/PointCloud2"
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;   ///< the YAML rosbag2 stores ("" if none)
  std::string type_description_hash;  ///< RIHS01_... (newer rosbag2), else ""
  std::uint64_t message_count = 0;
};

/// What one storage file holds.
struct StorageSummary {
  std::vector<TopicInfo> topics;
  std::uint64_t message_count = 0;
  std::int64_t start_ns = 0;  ///< earliest message timestamp [ns] (0 when empty)
  std::int64_t end_ns = 0;    ///< latest [ns]
};

/// Called per message with the index of its topic in StorageSummary::topics, the bag timestamp
/// [ns] (receive time) and the serialised message.
using MessageCallback = std::function<void(std::size_t topic, std::int64_t timestamp_ns,
                                           std::span<const std::uint8_t>)>;

class StorageReader {
 public:
  virtual ~StorageReader() = default;
  StorageReader() = default;
  StorageReader(const StorageReader&) = delete;
  StorageReader& operator=(const StorageReader&) = delete;
  StorageReader(StorageReader&&) = delete;
  StorageReader& operator=(StorageReader&&) = delete;

  virtual const StorageSummary& summary() const = 0;
  /// Every message of the topics with wanted[i] true (wanted.size() == topics.size()), in
  /// storage order. @throws ParseError naming the file on a corrupt record.
  virtual void readMessages(const std::vector<bool>& wanted, const MessageCallback& cb) = 0;
};

class StorageWriter {
 public:
  virtual ~StorageWriter() = default;
  StorageWriter() = default;
  StorageWriter(const StorageWriter&) = delete;
  StorageWriter& operator=(const StorageWriter&) = delete;
  StorageWriter(StorageWriter&&) = delete;
  StorageWriter& operator=(StorageWriter&&) = delete;

  /// Registers a topic; returns its index for write(). `definition` is the ros2msg text (MCAP
  /// stores it as the schema; sqlite3 in Humble stores none).
  virtual std::size_t addTopic(const TopicInfo& topic, const std::string& definition) = 0;
  virtual void write(std::size_t topic, std::int64_t timestamp_ns,
                     std::span<const std::uint8_t> data) = 0;
  /// Completes the file; `metadata_yaml` is the bag's metadata (sqlite3 keeps a copy inside).
  virtual void finish(const std::string& metadata_yaml) = 0;
};

/// Opens a rosbag2 sqlite3 file (schema versions 1-4: with or without offered_qos_profiles,
/// type_description_hash). @throws ParseError naming the file if it is not such a database.
std::unique_ptr<StorageReader> openSqliteStorage(const std::string& file);
/// Creates a sqlite3 file with the rosbag2 Humble schema (schema_version 3: tables schema,
/// metadata, topics with offered_qos_profiles, messages + timestamp index).
/// @throws IoError naming the file.
std::unique_ptr<StorageWriter> createSqliteStorage(const std::string& file);

/// Opens an MCAP file (ros2 profile; chunks uncompressed, zstd or lz4, CRCs checked when set).
/// @throws ParseError naming the file and byte offset on bad magic, a truncated or corrupt record.
std::unique_ptr<StorageReader> openMcapStorage(const std::string& file);
/// MCAP chunk compression.
enum class McapCompression { kNone, kZstd, kLz4 };
/// Creates an MCAP file: Header, Schema/Channel records, chunks (~4 MB) with message indexes,
/// DataEnd, a summary (schemas, channels, statistics, chunk indexes, summary offsets), Footer.
std::unique_ptr<StorageWriter> createMcapStorage(const std::string& file,
                                                 McapCompression compression);

}  // namespace srq::bag
