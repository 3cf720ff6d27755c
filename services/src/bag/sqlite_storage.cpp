// rosbag2's sqlite3 storage. sqlite3.h stays in this file.
#include <sqlite3.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include "srq/base/errors.hpp"
#include "srq/services/bag/storage.hpp"
#include "srq/services/files.hpp"

namespace srq::bag {
namespace {

/// A prepared statement, finalised on destruction.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& file) : file_(file) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      const std::string msg = sqlite3_errmsg(db);
      throw ParseError(file + ": not a rosbag2 sqlite3 storage (" + msg + ")");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&&) = delete;
  Statement& operator=(Statement&&) = delete;

  /// true while rows come. @throws ParseError naming the file (corrupt or truncated database).
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) {
      return true;
    }
    if (rc == SQLITE_DONE) {
      return false;
    }
    throw ParseError(file_ + ": corrupt sqlite3 storage (" +
                     sqlite3_errmsg(sqlite3_db_handle(stmt_)) + ")");
  }
  void reset() { sqlite3_reset(stmt_); }
  std::int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  std::string text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t != nullptr ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  }
  std::span<const std::uint8_t> blob(int col) const {
    const void* p = sqlite3_column_blob(stmt_, col);
    const int n = sqlite3_column_bytes(stmt_, col);
    return {static_cast<const std::uint8_t*>(p), static_cast<std::size_t>(n)};
  }
  void bind(int i, std::int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  void bind(int i, const std::string& s) {
    sqlite3_bind_text(stmt_, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void bind(int i, std::span<const std::uint8_t> b) {
    sqlite3_bind_blob64(stmt_, i, b.data(), b.size(), SQLITE_STATIC);
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  std::string file_;
};

class Database {
 public:
  Database(const std::string& file, int flags) : file_(file) {
    if (sqlite3_open_v2(file.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw IoError(file + ": cannot open sqlite3 storage (" + msg + ")");
    }
  }
  ~Database() { sqlite3_close(db_); }
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  Database(Database&&) = delete;
  Database& operator=(Database&&) = delete;

  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err != nullptr ? err : "unknown error";
      sqlite3_free(err);
      throw IoError(file_ + ": sqlite3: " + msg + " (in: " + sql.substr(0, 60) + ")");
    }
  }
  sqlite3* handle() const { return db_; }
  const std::string& file() const { return file_; }

 private:
  sqlite3* db_ = nullptr;
  std::string file_;
};

class SqliteReader final : public StorageReader {
 public:
  explicit SqliteReader(const std::string& file) : db_(file, SQLITE_OPEN_READONLY) {
    std::error_code ec;
    if (std::filesystem::file_size(file, ec) == 0 || ec) {
      throw ParseError(file + ": empty file, not a rosbag2 sqlite3 storage");
    }
    bool has_qos = false;
    bool has_hash = false;
    bool has_topics = false;
    {
      Statement cols(db_.handle(), "PRAGMA table_info(topics)", file);
      while (cols.step()) {
        has_topics = true;
        const std::string name = cols.text(1);
        has_qos = has_qos || name == "offered_qos_profiles";
        has_hash = has_hash || name == "type_description_hash";
      }
    }
    if (!has_topics) {
      throw ParseError(file + ": not a rosbag2 sqlite3 storage (no topics table)");
    }
    std::string sql = "SELECT id, name, type, serialization_format";
    sql += has_qos ? ", offered_qos_profiles" : ", ''";
    sql += has_hash ? ", type_description_hash" : ", ''";
    sql += " FROM topics ORDER BY id";
    Statement topics(db_.handle(), sql, file);
    while (topics.step()) {
      TopicInfo t;
      ids_.push_back(topics.integer(0));
      t.name = topics.text(1);
      t.type = topics.text(2);
      t.serialization_format = topics.text(3);
      t.offered_qos_profiles = topics.text(4);
      t.type_description_hash = topics.text(5);
      summary_.topics.push_back(std::move(t));
    }
    Statement counts(db_.handle(),
                     "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages "
                     "GROUP BY topic_id",
                     file);
    bool first = true;
    while (counts.step()) {
      const std::size_t k = indexOf(counts.integer(0));
      const auto n = static_cast<std::uint64_t>(counts.integer(1));
      summary_.topics[k].message_count = n;
      summary_.message_count += n;
      const std::int64_t t0 = counts.integer(2);
      const std::int64_t t1 = counts.integer(3);
      summary_.start_ns = first ? t0 : std::min(summary_.start_ns, t0);
      summary_.end_ns = first ? t1 : std::max(summary_.end_ns, t1);
      first = false;
    }
  }

  const StorageSummary& summary() const override { return summary_; }

  void readMessages(const std::vector<bool>& wanted, const MessageCallback& cb) override {
    Statement msgs(db_.handle(),
                   "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id",
                   db_.file());
    while (msgs.step()) {
      const std::size_t k = indexOf(msgs.integer(0));
      if (k < wanted.size() && wanted[k]) {
        cb(k, msgs.integer(1), msgs.blob(2));
      }
    }
  }

 private:
  std::size_t indexOf(std::int64_t topic_id) const {
    const auto it = std::find(ids_.begin(), ids_.end(), topic_id);
    if (it == ids_.end()) {
      throw ParseError(db_.file() + ": a message refers to topic id " + std::to_string(topic_id) +
                       ", which the topics table does not list");
    }
    return static_cast<std::size_t>(it - ids_.begin());
  }

  Database db_;
  std::vector<std::int64_t> ids_;
  StorageSummary summary_;
};

class SqliteWriter final : public StorageWriter {
 public:
  explicit SqliteWriter(const std::string& file)
      : db_(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) {
    // As rosbag2 records: no journal on disk, one transaction for the whole bag.
    db_.exec("PRAGMA journal_mode=MEMORY;");
    db_.exec("PRAGMA synchronous=OFF;");
    db_.exec("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);");
    db_.exec(
        "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,"
        "metadata TEXT NOT NULL);");
    db_.exec(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
        "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);");
    db_.exec(
        "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,"
        "timestamp INTEGER NOT NULL, data BLOB NOT NULL);");
    db_.exec("CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
    db_.exec("INSERT INTO schema (schema_version, ros_distro) VALUES (3, 'humble');");
    db_.exec("BEGIN TRANSACTION;");
    insert_ = std::make_unique<Statement>(
        db_.handle(), "INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);", file);
  }

  std::size_t addTopic(const TopicInfo& topic, const std::string& /*definition*/) override {
    Statement st(db_.handle(),
                 "INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles) "
                 "VALUES (?, ?, ?, ?, ?);",
                 db_.file());
    const auto id = static_cast<std::int64_t>(topics_ + 1);
    st.bind(1, id);
    st.bind(2, topic.name);
    st.bind(3, topic.type);
    st.bind(4, topic.serialization_format);
    st.bind(5, topic.offered_qos_profiles);
    if (st.step()) {
      throw IoError(db_.file() + ": unexpected row from INSERT");
    }
    return topics_++;
  }

  void write(std::size_t topic, std::int64_t timestamp_ns,
             std::span<const std::uint8_t> data) override {
    insert_->reset();
    insert_->bind(1, timestamp_ns);
    insert_->bind(2, static_cast<std::int64_t>(topic + 1));
    insert_->bind(3, data);
    try {
      insert_->step();
    } catch (const ParseError& e) {
      throw IoError(e.what());
    }
  }

  void finish(const std::string& metadata_yaml) override {
    insert_.reset();
    Statement st(db_.handle(), "INSERT INTO metadata (metadata_version, metadata) VALUES (5, ?);",
                 db_.file());
    st.bind(1, metadata_yaml);
    st.step();
    db_.exec("COMMIT;");
  }

 private:
  Database db_;
  std::unique_ptr<Statement> insert_;
  std::size_t topics_ = 0;
};

}  // namespace

std::unique_ptr<StorageReader> openSqliteStorage(const std::string& file) {
  if (!services::isRegularFile(file)) {
    throw IoError(file + ": no such file");
  }
  return std::make_unique<SqliteReader>(file);
}

std::unique_ptr<StorageWriter> createSqliteStorage(const std::string& file) {
  std::error_code ec;
  std::filesystem::remove(file, ec);
  return std::make_unique<SqliteWriter>(file);
}

}  // namespace srq::bag
