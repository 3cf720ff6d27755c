#include "srq/services/bag/bag.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/services/files.hpp"

namespace srq::bag {
namespace fs = std::filesystem;

namespace {

std::string storageOfFile(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".db3") {
    return "sqlite3";
  }
  if (ext == ".mcap") {
    return "mcap";
  }
  return "";
}

std::unique_ptr<StorageReader> openStorage(const std::string& storage, const std::string& file) {
  if (storage == "sqlite3") {
    return openSqliteStorage(file);
  }
  if (storage == "mcap") {
    return openMcapStorage(file);
  }
  throw ParseError(file + ": unknown storage '" + storage + "' (sqlite3 or mcap)");
}

}  // namespace

const TopicInfo* BagInfo::topic(const std::string& name) const {
  for (const TopicInfo& t : topics) {
    if (t.name == name) {
      return &t;
    }
  }
  return nullptr;
}

BagReader::BagReader(const std::string& path) {
  info_.path = path;
  const fs::path p(path);
  if (services::isDirectory(p)) {
    const fs::path meta = p / "metadata.yaml";
    if (services::isRegularFile(meta)) {
      YAML::Node root;
      try {
        root = YAML::LoadFile(meta.string());
      } catch (const YAML::Exception& e) {
        throw ParseError(meta.string() + ": not YAML (" + e.what() + ")");
      }
      const YAML::Node info = root["rosbag2_bagfile_information"];
      if (!info || !info["storage_identifier"] || !info["relative_file_paths"]) {
        throw ParseError(meta.string() +
                         ": not rosbag2 metadata (no rosbag2_bagfile_information with "
                         "storage_identifier and relative_file_paths)");
      }
      try {
        info_.storage = info["storage_identifier"].as<std::string>();
        for (const auto& f : info["relative_file_paths"]) {
          info_.files.push_back((p / f.as<std::string>()).string());
        }
      } catch (const YAML::Exception& e) {
        throw ParseError(meta.string() + ": " + e.what());
      }
    } else {
      std::error_code ec;
      for (fs::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::directory_entry& e = *it;
        const std::string s = storageOfFile(e.path());
        if (!s.empty()) {
          info_.storage = s;
          info_.files.push_back(e.path().string());
        }
      }
      std::sort(info_.files.begin(), info_.files.end());
    }
    if (info_.files.empty()) {
      throw IoError(path + ": not a bag (no metadata.yaml and no .db3 or .mcap file)");
    }
  } else if (services::isRegularFile(p)) {
    info_.storage = storageOfFile(p);
    if (info_.storage.empty()) {
      throw InputError(path + ": not a bag file (expected a .db3 or .mcap file or a bag folder)");
    }
    info_.files.push_back(path);
  } else {
    throw IoError(path + ": no such bag (file or folder)");
  }
  bool first = true;
  for (const std::string& f : info_.files) {
    readers_.push_back(openStorage(info_.storage, f));
    const StorageSummary& s = readers_.back()->summary();
    for (const TopicInfo& t : s.topics) {
      auto it = std::find_if(info_.topics.begin(), info_.topics.end(),
                             [&](const TopicInfo& x) { return x.name == t.name; });
      if (it == info_.topics.end()) {
        info_.topics.push_back(t);
      } else {
        it->message_count += t.message_count;
      }
    }
    if (s.message_count > 0) {
      info_.start_ns = first ? s.start_ns : std::min(info_.start_ns, s.start_ns);
      info_.end_ns = first ? s.end_ns : std::max(info_.end_ns, s.end_ns);
      first = false;
    }
    info_.message_count += s.message_count;
  }
}

BagReader::~BagReader() = default;

void BagReader::readMessages(const std::vector<std::string>& topics, const MessageCallback& cb) {
  for (const auto& reader : readers_) {
    const StorageSummary& s = reader->summary();
    std::vector<bool> wanted(s.topics.size(), false);
    std::vector<std::size_t> merged(s.topics.size(), 0);
    for (std::size_t i = 0; i < s.topics.size(); ++i) {
      wanted[i] = std::find(topics.begin(), topics.end(), s.topics[i].name) != topics.end();
      for (std::size_t k = 0; k < info_.topics.size(); ++k) {
        if (info_.topics[k].name == s.topics[i].name) {
          merged[i] = k;
        }
      }
    }
    reader->readMessages(wanted, [&](std::size_t t, std::int64_t ns,
                                     std::span<const std::uint8_t> d) { cb(merged[t], ns, d); });
  }
}

namespace {
std::string formatTime(std::int64_t ns) {
  const auto s = static_cast<std::time_t>(ns / 1000000000LL);
  std::tm tm{};
  gmtime_r(&s, &tm);
  return formatted(
      "%04d-%02d-%02d %02d:%02d:%02d.%09lld UTC (%lld.%09lld)", tm.tm_year + 1900, tm.tm_mon + 1,
      tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<long long>(ns % 1000000000LL),
      static_cast<long long>(ns / 1000000000LL), static_cast<long long>(ns % 1000000000LL));
}
}  // namespace

std::string formatBagInfo(const BagInfo& info) {
  std::ostringstream os;
  std::uintmax_t bytes = 0;
  for (const auto& f : info.files) {
    std::error_code ec;
    bytes += fs::file_size(f, ec);
  }
  const std::string dur = formatted("%.9fs", static_cast<double>(info.durationNs()) * 1e-9);
  os << "Files:             ";
  for (std::size_t i = 0; i < info.files.size(); ++i) {
    os << (i == 0 ? "" : "\n                   ") << fs::path(info.files[i]).filename().string();
  }
  os << "\nBag size:          " << bytes << " B\n"
     << "Storage id:        " << info.storage << "\n"
     << "Duration:          " << dur << "\n"
     << "Start:             " << formatTime(info.start_ns) << "\n"
     << "End:               " << formatTime(info.end_ns) << "\n"
     << "Messages:          " << info.message_count << "\n"
     << "Topic information: ";
  for (std::size_t i = 0; i < info.topics.size(); ++i) {
    const TopicInfo& t = info.topics[i];
    os << (i == 0 ? "" : "                   ") << "Topic: " << t.name << " | Type: " << t.type
       << " | Count: " << t.message_count << " | Serialization Format: " << t.serialization_format
       << "\n";
  }
  if (info.topics.empty()) {
    os << "\n";
  }
  return os.str();
}

std::string qosProfileYaml(bool latched) {
  // rmw QoS enums: history 1 keep last, reliability 1 reliable, durability 1 transient local /
  // 2 volatile, liveliness 1 automatic; deadline/lifespan 0 = default (none).
  return std::string("- history: 1\n  depth: 1\n  reliability: 1\n  durability: ") +
         (latched ? "1" : "2") +
         "\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n"
         "  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n"
         "  avoid_ros_namespace_conventions: false";
}

std::string metadataYaml(const BagInfo& info) {
  YAML::Emitter y;
  auto time_map = [&](const char* key, std::int64_t ns) {
    y << YAML::Key << key << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds"
      << YAML::Value << ns << YAML::EndMap;
  };
  auto start_map = [&](std::int64_t ns) {
    y << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key
      << "nanoseconds_since_epoch" << YAML::Value << ns << YAML::EndMap;
  };
  y << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value
    << YAML::BeginMap;
  y << YAML::Key << "version" << YAML::Value << 5;
  y << YAML::Key << "storage_identifier" << YAML::Value << info.storage;
  time_map("duration", info.durationNs());
  start_map(info.start_ns);
  y << YAML::Key << "message_count" << YAML::Value << info.message_count;
  y << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const TopicInfo& t : info.topics) {
    y << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "name" << YAML::Value << t.name;
    y << YAML::Key << "type" << YAML::Value << t.type;
    y << YAML::Key << "serialization_format" << YAML::Value << t.serialization_format;
    y << YAML::Key << "offered_qos_profiles" << YAML::Value << YAML::DoubleQuoted
      << t.offered_qos_profiles;
    y << YAML::EndMap;
    y << YAML::Key << "message_count" << YAML::Value << t.message_count << YAML::EndMap;
  }
  y << YAML::EndSeq;
  y << YAML::Key << "compression_format" << YAML::Value << YAML::DoubleQuoted << "";
  y << YAML::Key << "compression_mode" << YAML::Value << YAML::DoubleQuoted << "";
  y << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : info.files) {
    y << fs::path(f).filename().string();
  }
  y << YAML::EndSeq;
  y << YAML::Key << "files" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : info.files) {
    y << YAML::BeginMap << YAML::Key << "path" << YAML::Value << fs::path(f).filename().string();
    start_map(info.start_ns);
    time_map("duration", info.durationNs());
    y << YAML::Key << "message_count" << YAML::Value << info.message_count << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

BagWriter::BagWriter(const std::string& folder, const std::string& storage,
                     McapCompression compression)
    : folder_(folder), storage_(storage) {
  if (storage != "sqlite3" && storage != "mcap") {
    throw InvalidArgument(folder + ": storage must be sqlite3 or mcap, not '" + storage + "'");
  }
  if (services::pathExists(folder)) {
    throw IoError(folder + ": already exists (a bag is written into a new folder)");
  }
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) {
    throw IoError(folder + ": cannot create folder (" + ec.message() + ")");
  }
  std::string stem = fs::path(folder).lexically_normal().filename().string();
  if (stem.empty() || stem == "." || stem == "..") {
    stem = "bag";
  }
  file_name_ = stem + "_0." + (storage == "sqlite3" ? "db3" : "mcap");
  const std::string file = (fs::path(folder) / file_name_).string();
  writer_ = storage == "sqlite3" ? createSqliteStorage(file) : createMcapStorage(file, compression);
}

BagWriter::~BagWriter() {
  if (!closed_) {
    try {
      close();
    } catch (const std::exception& e) {
      std::cerr << "srq: " << folder_ << ": closing the bag failed: " << e.what() << "\n";
    }
  }
}

std::size_t BagWriter::addTopic(const std::string& name, const std::string& type, bool latched,
                                const std::string& definition) {
  TopicInfo t;
  t.name = name;
  t.type = type;
  t.offered_qos_profiles = qosProfileYaml(latched);
  const std::size_t k = writer_->addTopic(t, definition);
  topics_.push_back(t);
  return k;
}

void BagWriter::write(std::size_t topic, std::int64_t timestamp_ns,
                      std::span<const std::uint8_t> data) {
  writer_->write(topic, timestamp_ns, data);
  ++topics_.at(topic).message_count;
  if (messages_ == 0) {
    start_ns_ = end_ns_ = timestamp_ns;
  }
  start_ns_ = std::min(start_ns_, timestamp_ns);
  end_ns_ = std::max(end_ns_, timestamp_ns);
  ++messages_;
}

void BagWriter::close() {
  if (closed_) {
    return;
  }
  closed_ = true;
  BagInfo info;
  info.storage = storage_;
  info.files = {file_name_};
  info.topics = topics_;
  info.message_count = messages_;
  info.start_ns = start_ns_;
  info.end_ns = end_ns_;
  const std::string yaml = metadataYaml(info);
  writer_->finish(yaml);
  writer_.reset();
  const fs::path meta = fs::path(folder_) / "metadata.yaml";
  std::ofstream out(meta, std::ios::binary | std::ios::trunc);
  out << yaml;
  if (!out) {
    throw IoError(meta.string() + ": cannot write");
  }
}

}  // namespace srq::bag
