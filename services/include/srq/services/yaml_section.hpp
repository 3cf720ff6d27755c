#pragma once
// Reading YAML into Options structs in one place. A Section remembers
// which keys were read; finish() rejects the rest as unknown, so a misspelled key fails at
// start-up.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "srq/base/errors.hpp"

namespace srq::config {

class Section {
 public:
  /// @param node a YAML map (or null for an absent section)
  /// @param path key path for messages, e.g. "risk.srq"
  /// @param file file name for messages
  Section(YAML::Node node, std::string path, std::string file);

  /// Loads a YAML file. @throws ParseError naming the file if it cannot be read or parsed.
  static Section fromFile(const std::string& file);
  /// Parses YAML text (tests, inline scenarios). @throws ParseError.
  static Section fromString(const std::string& text, const std::string& name);

  bool has(const std::string& key) const;
  /// Reads key into value if present (value keeps its default otherwise).
  /// @throws ConfigError naming file and key path on a wrong type.
  template <typename T>
  void get(const std::string& key, T& value) {
    if (has(key)) {
      value = as<T>(key);
    }
  }
  /// Reads a key that must be present. @throws ConfigError if missing or of the wrong type.
  template <typename T>
  T require(const std::string& key) {
    if (!has(key)) {
      fail(key, "is required");
    }
    return as<T>(key);
  }
  /// A required path, taken from `base` when relative, that must name a regular file.
  /// @throws ConfigError "<file>: <path>.<key>: no such file: <resolved>" otherwise.
  std::string requireFile(const std::filesystem::path& base, const std::string& key);
  /// A child map; an absent key gives an empty section. Marks the key as read.
  Section child(const std::string& key);
  /// Children of a sequence key, each as a section ("key[i]"). Absent: empty.
  std::vector<Section> children(const std::string& key);
  /// The raw node of a key (marks it read).
  YAML::Node raw(const std::string& key);

  /// @throws ConfigError naming every key that was not read.
  void finish() const;
  /// @throws ConfigError "<file>: <path>.<key>: <what>".
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  /// Notes on stderr that `key` of this section is deprecated: "<file>: <path>.<key> is
  /// deprecated; <instead>". The value is still read by the caller.
  void deprecated(const std::string& key, const std::string& instead) const;
  /// The end of reading `options` from this section: finish(), then the options must pass their
  /// Validate(): else fail() on the field it names (a key of this section, or a dotted path below
  /// it).
  template <typename Options>
  void finishValid(const Options& options) const {
    finish();
    if (const auto e = options.Validate()) {
      fail(e->field, e->message);
    }
  }

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  /// "<path>.<key>" (or "key" at top level).
  std::string keyPath(const std::string& key) const;

 private:
  template <typename T>
  T as(const std::string& key) {
    used_.insert(key);
    try {
      return node_[key].as<T>();
    } catch (const YAML::Exception& e) {
      fail(key, std::string("has the wrong type (") + e.msg + ")");
    }
  }

  YAML::Node node_;
  std::string path_;
  std::string file_;
  std::set<std::string> used_;
};

// SRQ_SECTION_GET(section, options, a, b, c) reads each key of `section` named like a member of
// `options` into that member when present: section.get("a", options.a); section.get("b",
// options.b); ... The YAML key is the member's name by construction, so a configuration key
// cannot drift from its field, and a reader lists every field once (the technique of
// nlohmann-json's NLOHMANN_DEFINE_TYPE macros). Keys that are not a member's name, or that need
// parsing, are read with Section::get/require.
// NOLINTBEGIN(cppcoreguidelines-macro-usage): a field's name as a string is only a macro away.
#define SRQ_SECTION_GET(section, options, ...)                            \
  do {                                                                    \
    SRQ_DETAIL_EXPAND(SRQ_DETAIL_GET_EACH(section, options, __VA_ARGS__)) \
  } while (false)
// Rescans the list 4 * 4 * 4 = 64 times: enough for 64 fields in one call.
#define SRQ_DETAIL_EXPAND(...) \
  SRQ_DETAIL_EXPAND16(SRQ_DETAIL_EXPAND16(SRQ_DETAIL_EXPAND16(SRQ_DETAIL_EXPAND16(__VA_ARGS__))))
#define SRQ_DETAIL_EXPAND16(...) \
  SRQ_DETAIL_EXPAND4(SRQ_DETAIL_EXPAND4(SRQ_DETAIL_EXPAND4(SRQ_DETAIL_EXPAND4(__VA_ARGS__))))
#define SRQ_DETAIL_EXPAND4(...) \
  SRQ_DETAIL_EXPAND1(SRQ_DETAIL_EXPAND1(SRQ_DETAIL_EXPAND1(SRQ_DETAIL_EXPAND1(__VA_ARGS__))))
#define SRQ_DETAIL_EXPAND1(...) __VA_ARGS__
#define SRQ_DETAIL_GET_EACH(section, options, field, ...) \
  (section).get(#field, (options).field);                 \
  __VA_OPT__(SRQ_DETAIL_GET_AGAIN SRQ_DETAIL_PARENS(section, options, __VA_ARGS__))
#define SRQ_DETAIL_PARENS ()
#define SRQ_DETAIL_GET_AGAIN() SRQ_DETAIL_GET_EACH
// NOLINTEND(cppcoreguidelines-macro-usage)

/// `text` as a YAML double-quoted scalar (quotes, backslashes and control characters escaped),
/// for the files srq writes by hand and reads back through Section.
std::string yamlQuoted(std::string_view text);

}  // namespace srq::config
