// MCAP storage (the format rosbag2_storage_mcap writes; spec: mcap.dev/spec). zstd.h and lz4frame.h
// stay in this file.
#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "srq/base/errors.hpp"
#include "srq/services/bag/storage.hpp"
#include "srq/services/files.hpp"

namespace srq::bag {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

std::uint32_t crc32(const std::uint8_t* p, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) {
        c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      }
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < n; ++i) {
    c = table[(c ^ p[i]) & 0xFFU] ^ (c >> 8);
  }
  return c ^ 0xFFFFFFFFU;
}

/// Bounds-checked little-endian reads over a byte range; errors name the file and the absolute
/// byte offset.
class Cursor {
 public:
  Cursor(const std::uint8_t* p, std::size_t n, std::size_t base, const std::string& file,
         const char* where)
      : p_(p), n_(n), base_(base), file_(file), where_(where) {}

  [[noreturn]] void fail(const std::string& msg) const {
    throw ParseError(file_ + ": " + where_ + " byte " + std::to_string(base_ + pos_) + ": " + msg);
  }
  void need(std::size_t k) const {
    if (k > n_ - pos_) {
      fail("truncated record (needs " + std::to_string(k) + " bytes, " + std::to_string(n_ - pos_) +
           " left)");
    }
  }
  template <typename T>
  T num() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));  // MCAP is little endian; so is every srq host
    pos_ += sizeof(T);
    return v;
  }
  std::string str() {
    const auto len = num<std::uint32_t>();
    need(len);
    std::string s(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return s;
  }
  std::span<const std::uint8_t> bytes(std::size_t len) {
    need(len);
    std::span<const std::uint8_t> s(p_ + pos_, len);
    pos_ += len;
    return s;
  }
  std::map<std::string, std::string> strMap() {
    const auto len = num<std::uint32_t>();
    need(len);
    const std::size_t end = pos_ + len;
    std::map<std::string, std::string> m;
    while (pos_ < end) {
      std::string k = str();
      m[k] = str();
    }
    if (pos_ != end) {
      fail("map overruns its length");
    }
    return m;
  }
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return n_ - pos_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t base_;
  const std::string& file_;
  const char* where_;
  std::size_t pos_ = 0;
};

struct Channel {
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string encoding;
  std::map<std::string, std::string> metadata;
};

class McapReader final : public StorageReader {
 public:
  explicit McapReader(const std::string& file) : file_(file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      throw IoError(file + ": cannot open file");
    }
    data_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (data_.empty()) {
      throw ParseError(file + ": empty file, not an MCAP storage");
    }
    if (data_.size() < 2 * kMagic.size() ||
        std::memcmp(data_.data(), kMagic.data(), kMagic.size()) != 0) {
      throw ParseError(file + ": not an MCAP file (bad magic)");
    }
    if (std::memcmp(data_.data() + data_.size() - kMagic.size(), kMagic.data(), kMagic.size()) !=
        0) {
      throw ParseError(file + ": truncated MCAP file (no closing magic after " +
                       std::to_string(data_.size()) + " bytes)");
    }
    // One pass over everything: channels, schemas, counts and times.
    scan([this](std::uint16_t channel, std::int64_t t, std::span<const std::uint8_t>) {
      auto& c = counts_[channel];
      ++c;
      if (summary_.message_count == 0) {
        summary_.start_ns = summary_.end_ns = t;
      }
      summary_.start_ns = std::min(summary_.start_ns, t);
      summary_.end_ns = std::max(summary_.end_ns, t);
      ++summary_.message_count;
    });
    for (const auto& [id, ch] : channels_) {
      TopicInfo t;
      t.name = ch.topic;
      t.type = schemas_.contains(ch.schema_id) ? schemas_[ch.schema_id] : "";
      t.serialization_format = ch.encoding;
      if (auto it = ch.metadata.find("offered_qos_profiles"); it != ch.metadata.end()) {
        t.offered_qos_profiles = it->second;
      }
      t.message_count = counts_[id];
      topic_of_channel_[id] = summary_.topics.size();
      summary_.topics.push_back(std::move(t));
    }
  }

  const StorageSummary& summary() const override { return summary_; }

  void readMessages(const std::vector<bool>& wanted, const MessageCallback& cb) override {
    scan([&](std::uint16_t channel, std::int64_t t, std::span<const std::uint8_t> d) {
      const std::size_t k = topic_of_channel_.at(channel);
      if (k < wanted.size() && wanted[k]) {
        cb(k, t, d);
      }
    });
  }

 private:
  using RawCallback =
      std::function<void(std::uint16_t, std::int64_t, std::span<const std::uint8_t>)>;

  /// Parses the records in [p, p + n) (the file body or a decompressed chunk).
  void records(const std::uint8_t* p, std::size_t n, std::size_t base, const char* where,
               const RawCallback& cb, bool* saw_footer) {
    Cursor c(p, n, base, file_, where);
    while (c.left() > 0) {
      if (saw_footer != nullptr && c.left() == kMagic.size()) {
        break;  // closing magic
      }
      const auto op = c.num<std::uint8_t>();
      const auto len = c.num<std::uint64_t>();
      if (len > c.left()) {
        c.fail("record 0x" + std::to_string(op) + " of length " + std::to_string(len) +
               " runs past the end (truncated or corrupt)");
      }
      const std::size_t start = c.pos();
      Cursor r(p + start, len, base + start, file_, where);
      c.bytes(len);
      switch (op) {
        case kSchema: {
          const auto id = r.num<std::uint16_t>();
          schemas_[id] = r.str();
          break;
        }
        case kChannel: {
          const auto id = r.num<std::uint16_t>();
          Channel ch;
          ch.schema_id = r.num<std::uint16_t>();
          ch.topic = r.str();
          ch.encoding = r.str();
          ch.metadata = r.strMap();
          channels_[id] = std::move(ch);
          break;
        }
        case kMessage: {
          const auto ch = r.num<std::uint16_t>();
          r.num<std::uint32_t>();  // sequence
          const auto log_time = r.num<std::uint64_t>();
          r.num<std::uint64_t>();  // publish time
          if (!channels_.contains(ch)) {
            r.fail("message on channel " + std::to_string(ch) + " before its Channel record");
          }
          cb(ch, static_cast<std::int64_t>(log_time), r.bytes(r.left()));
          break;
        }
        case kChunk:
          chunk(r, cb);
          break;
        case kFooter:
          if (saw_footer != nullptr) {
            *saw_footer = true;
          }
          break;
        default:
          break;  // header, indexes, statistics, attachments, metadata: not needed
      }
    }
  }

  void chunk(Cursor& r, const RawCallback& cb) {
    r.num<std::uint64_t>();  // start time
    r.num<std::uint64_t>();  // end time
    const auto usize = r.num<std::uint64_t>();
    const auto ucrc = r.num<std::uint32_t>();
    const std::string compression = r.str();
    const auto csize = r.num<std::uint64_t>();
    const std::span<const std::uint8_t> comp = r.bytes(csize);
    if (usize > (std::uint64_t{1} << 34)) {
      r.fail("chunk claims " + std::to_string(usize) + " uncompressed bytes");
    }
    // Neither codec can expand its input beyond a fixed ratio (zstd: an RLE block of 4 bytes gives
    // at most 128 KiB; lz4: at most 255 bytes per input byte), so a larger claim is corrupt, and
    // checking it before allocating keeps a few bytes from reserving gigabytes.
    const std::uint64_t max_ratio = compression == "zstd" ? 32768 : 256;
    if (!compression.empty() && usize > max_ratio * csize + (std::uint64_t{1} << 17)) {
      r.fail("chunk claims " + std::to_string(usize) + " uncompressed bytes from " +
             std::to_string(csize) + " " + compression + " bytes");
    }
    std::vector<std::uint8_t> plain;
    if (compression.empty()) {
      plain.assign(comp.begin(), comp.end());
    } else if (compression == "zstd") {
      plain.resize(usize);
      const std::size_t got = ZSTD_decompress(plain.data(), plain.size(), comp.data(), comp.size());
      if (ZSTD_isError(got) != 0U || got != usize) {
        r.fail(std::string("zstd chunk does not decompress to its size (") +
               (ZSTD_isError(got) != 0U ? ZSTD_getErrorName(got) : "size mismatch") + ")");
      }
    } else if (compression == "lz4") {
      plain.resize(usize);
      LZ4F_dctx* ctx = nullptr;
      if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)) != 0U) {
        r.fail("lz4: cannot create a decompression context");
      }
      std::size_t out_pos = 0;
      std::size_t in_pos = 0;
      std::size_t ret = 1;
      while (ret != 0 && in_pos < comp.size() && out_pos <= plain.size()) {
        std::size_t out_n = plain.size() - out_pos;
        std::size_t in_n = comp.size() - in_pos;
        ret = LZ4F_decompress(ctx, plain.data() + out_pos, &out_n, comp.data() + in_pos, &in_n,
                              nullptr);
        if (LZ4F_isError(ret) != 0U) {
          LZ4F_freeDecompressionContext(ctx);
          r.fail(std::string("lz4 chunk is corrupt (") + LZ4F_getErrorName(ret) + ")");
        }
        out_pos += out_n;
        in_pos += in_n;
        if (out_n == 0 && in_n == 0) {
          break;
        }
      }
      LZ4F_freeDecompressionContext(ctx);
      if (out_pos != usize || ret != 0) {
        r.fail("lz4 chunk does not decompress to its size");
      }
    } else {
      r.fail("chunk compression '" + compression + "' is not supported (none, zstd, lz4)");
    }
    if (plain.size() != usize) {
      r.fail("chunk holds " + std::to_string(plain.size()) + " bytes, header says " +
             std::to_string(usize));
    }
    if (ucrc != 0 && crc32(plain.data(), plain.size()) != ucrc) {
      r.fail("chunk CRC mismatch (corrupt)");
    }
    records(plain.data(), plain.size(), 0, "chunk", cb, nullptr);
  }

  void scan(const RawCallback& cb) {
    bool footer = false;
    records(data_.data() + kMagic.size(), data_.size() - kMagic.size(), kMagic.size(), "", cb,
            &footer);
    if (!footer) {
      throw ParseError(file_ + ": truncated MCAP file (no Footer record)");
    }
  }

  std::string file_;
  std::vector<std::uint8_t> data_;
  std::map<std::uint16_t, std::string> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::map<std::uint16_t, std::uint64_t> counts_;
  std::map<std::uint16_t, std::size_t> topic_of_channel_;
  StorageSummary summary_;
};

// ---- writer ----------------------------------------------------------------------------------

class Bytes {
 public:
  template <typename T>
  void num(T v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
  }
  void str(const std::string& s) {
    num(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  void raw(std::span<const std::uint8_t> s) { b.insert(b.end(), s.begin(), s.end()); }
  std::vector<std::uint8_t> b;
};

/// opcode + u64 length + body.
void record(Bytes& out, std::uint8_t op, const Bytes& body) {
  out.num(op);
  out.num(static_cast<std::uint64_t>(body.b.size()));
  out.raw(body.b);
}

class McapWriter final : public StorageWriter {
 public:
  McapWriter(const std::string& file, McapCompression compression)
      : file_(file), out_(file, std::ios::binary | std::ios::trunc), compression_(compression) {
    if (!out_) {
      throw IoError(file + ": cannot create MCAP file");
    }
    Bytes b;
    b.raw(kMagic);
    Bytes header;
    header.str("ros2");
    header.str("srq");
    record(b, kHeader, header);
    emit(b);
  }

  std::size_t addTopic(const TopicInfo& topic, const std::string& definition) override {
    const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
    Bytes s;
    s.num(id);
    s.str(topic.type);
    s.str("ros2msg");
    s.str(definition);
    Bytes c;
    c.num(id);  // channel id
    c.num(id);  // schema id
    c.str(topic.name);
    c.str(topic.serialization_format);
    Bytes meta;
    meta.str("offered_qos_profiles");
    meta.str(topic.offered_qos_profiles);
    c.num(static_cast<std::uint32_t>(meta.b.size()));
    c.raw(meta.b);
    schemas_.push_back(s);
    channels_.push_back(c);
    counts_.push_back(0);
    Bytes b;
    record(b, kSchema, s);
    record(b, kChannel, c);
    flushChunk();
    emit(b);
    return id - 1U;
  }

  void write(std::size_t topic, std::int64_t timestamp_ns,
             std::span<const std::uint8_t> data) override {
    const auto ch = static_cast<std::uint16_t>(topic + 1);
    const auto t = static_cast<std::uint64_t>(timestamp_ns);
    if (chunk_.b.empty()) {
      chunk_start_ = chunk_end_ = t;
    }
    chunk_start_ = std::min(chunk_start_, t);
    chunk_end_ = std::max(chunk_end_, t);
    if (messages_ == 0) {
      start_ = end_ = t;
    }
    start_ = std::min(start_, t);
    end_ = std::max(end_, t);
    index_[ch].emplace_back(t, chunk_.b.size());
    Bytes m;
    m.num(ch);
    m.num(static_cast<std::uint32_t>(counts_[topic]));
    m.num(t);
    m.num(t);
    m.raw(data);
    record(chunk_, kMessage, m);
    ++counts_[topic];
    ++messages_;
    if (chunk_.b.size() >= kChunkBytes) {
      flushChunk();
    }
  }

  void finish(const std::string& /*metadata_yaml*/) override {
    flushChunk();
    Bytes b;
    Bytes data_end;
    data_end.num(std::uint32_t{0});
    record(b, kDataEnd, data_end);
    emit(b);
    const std::uint64_t summary_start = pos_;
    Bytes summary;
    std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
    auto group = [&](std::uint8_t op, const std::vector<Bytes>& items) {
      if (items.empty()) {
        return;
      }
      const std::uint64_t g0 = summary_start + summary.b.size();
      for (const Bytes& it : items) {
        record(summary, op, it);
      }
      groups.emplace_back(op, g0, summary_start + summary.b.size() - g0);
    };
    group(kSchema, schemas_);
    group(kChannel, channels_);
    Bytes stats;
    stats.num(messages_);
    stats.num(static_cast<std::uint16_t>(schemas_.size()));
    stats.num(static_cast<std::uint32_t>(channels_.size()));
    stats.num(std::uint32_t{0});  // attachments
    stats.num(std::uint32_t{0});  // metadata
    stats.num(static_cast<std::uint32_t>(chunk_indexes_.size()));
    stats.num(start_);
    stats.num(end_);
    Bytes counts;
    for (std::size_t i = 0; i < counts_.size(); ++i) {
      counts.num(static_cast<std::uint16_t>(i + 1));
      counts.num(counts_[i]);
    }
    stats.num(static_cast<std::uint32_t>(counts.b.size()));
    stats.raw(counts.b);
    group(kStatistics, {stats});
    group(kChunkIndex, chunk_indexes_);
    const std::uint64_t offsets_start = summary_start + summary.b.size();
    for (const auto& [op, g0, glen] : groups) {
      Bytes so;
      so.num(op);
      so.num(g0);
      so.num(glen);
      record(summary, kSummaryOffset, so);
    }
    Bytes footer;
    footer.num(summary_start);
    footer.num(offsets_start);
    footer.num(std::uint32_t{0});
    record(summary, kFooter, footer);
    summary.raw(kMagic);
    emit(summary);
    out_.flush();
    if (!out_) {
      throw IoError(file_ + ": write failed");
    }
  }

 private:
  static constexpr std::size_t kChunkBytes = std::size_t{4} << 20;

  void emit(const Bytes& b) {
    out_.write(reinterpret_cast<const char*>(b.b.data()), static_cast<std::streamsize>(b.b.size()));
    if (!out_) {
      throw IoError(file_ + ": write failed");
    }
    pos_ += b.b.size();
  }

  void flushChunk() {
    if (chunk_.b.empty()) {
      return;
    }
    std::vector<std::uint8_t> comp;
    std::string name;
    if (compression_ == McapCompression::kZstd) {
      name = "zstd";
      comp.resize(ZSTD_compressBound(chunk_.b.size()));
      const std::size_t n =
          ZSTD_compress(comp.data(), comp.size(), chunk_.b.data(), chunk_.b.size(), 3);
      if (ZSTD_isError(n) != 0U) {
        throw IoError(file_ + ": zstd compression failed");
      }
      comp.resize(n);
    } else if (compression_ == McapCompression::kLz4) {
      name = "lz4";
      comp.resize(LZ4F_compressFrameBound(chunk_.b.size(), nullptr));
      const std::size_t n =
          LZ4F_compressFrame(comp.data(), comp.size(), chunk_.b.data(), chunk_.b.size(), nullptr);
      if (LZ4F_isError(n) != 0U) {
        throw IoError(file_ + ": lz4 compression failed");
      }
      comp.resize(n);
    } else {
      comp = chunk_.b;
    }
    Bytes c;
    c.num(chunk_start_);
    c.num(chunk_end_);
    c.num(static_cast<std::uint64_t>(chunk_.b.size()));
    c.num(crc32(chunk_.b.data(), chunk_.b.size()));
    c.str(name);
    c.num(static_cast<std::uint64_t>(comp.size()));
    c.raw(comp);
    Bytes b;
    record(b, kChunk, c);
    const std::uint64_t chunk_offset = pos_;
    const std::uint64_t chunk_length = b.b.size();
    // Message indexes right after the chunk, one per channel.
    Bytes offsets;
    std::uint64_t index_length = 0;
    for (const auto& [ch, entries] : index_) {
      Bytes mi;
      mi.num(ch);
      mi.num(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [t, off] : entries) {
        mi.num(t);
        mi.num(static_cast<std::uint64_t>(off));
      }
      offsets.num(ch);
      offsets.num(chunk_offset + b.b.size());
      const std::size_t before = b.b.size();
      record(b, kMessageIndex, mi);
      index_length += b.b.size() - before;
    }
    Bytes ci;
    ci.num(chunk_start_);
    ci.num(chunk_end_);
    ci.num(chunk_offset);
    ci.num(chunk_length);
    ci.num(static_cast<std::uint32_t>(offsets.b.size()));
    ci.raw(offsets.b);
    ci.num(index_length);
    ci.str(name);
    ci.num(static_cast<std::uint64_t>(comp.size()));
    ci.num(static_cast<std::uint64_t>(chunk_.b.size()));
    chunk_indexes_.push_back(ci);
    emit(b);
    chunk_.b.clear();
    index_.clear();
  }

  std::string file_;
  std::ofstream out_;
  McapCompression compression_;
  std::uint64_t pos_ = 0;
  std::vector<Bytes> schemas_;
  std::vector<Bytes> channels_;
  std::vector<std::uint64_t> counts_;
  std::vector<Bytes> chunk_indexes_;
  Bytes chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::size_t>>> index_;
  std::uint64_t chunk_start_ = 0;
  std::uint64_t chunk_end_ = 0;
  std::uint64_t start_ = 0;
  std::uint64_t end_ = 0;
  std::uint64_t messages_ = 0;
};

}  // namespace

std::unique_ptr<StorageReader> openMcapStorage(const std::string& file) {
  if (!services::isRegularFile(file)) {
    throw IoError(file + ": no such file");
  }
  return std::make_unique<McapReader>(file);
}

std::unique_ptr<StorageWriter> createMcapStorage(const std::string& file,
                                                 McapCompression compression) {
  return std::make_unique<McapWriter>(file, compression);
}

}  // namespace srq::bag
