#include "srq/services/yaml_section.hpp"

#include <iostream>
#include <utility>

#include "srq/services/files.hpp"

namespace srq::config {

Section::Section(YAML::Node node, std::string path, std::string file)
    : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw ConfigError(file_ + ": " + (path_.empty() ? std::string("top level") : path_) +
                      ": expected a map of keys");
  }
}

Section Section::fromFile(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ParseError(file + ": cannot open file");
  } catch (const YAML::Exception& e) {
    throw ParseError(file + ": not valid YAML: " + e.what());
  }
  return {root, "", file};
}

Section Section::fromString(const std::string& text, const std::string& name) {
  try {
    return {YAML::Load(text), "", name};
  } catch (const YAML::Exception& e) {
    throw ParseError(name + ": not valid YAML: " + e.what());
  }
}

bool Section::has(const std::string& key) const {
  return node_ && node_.IsMap() && node_[key] && !node_[key].IsNull();
}

std::string Section::keyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string Section::requireFile(const std::filesystem::path& base, const std::string& key) {
  std::string path = services::resolvePath(base, require<std::string>(key));
  if (!services::isRegularFile(path)) {
    fail(key, "no such file: " + path);
  }
  return path;
}

Section Section::child(const std::string& key) {
  used_.insert(key);
  if (!has(key)) {
    return {YAML::Node(), keyPath(key), file_};
  }
  const YAML::Node node = node_[key];
  if (!node.IsMap()) {
    fail(key, "must be a map");
  }
  return {node, keyPath(key), file_};
}

std::vector<Section> Section::children(const std::string& key) {
  used_.insert(key);
  std::vector<Section> out;
  if (!has(key)) {
    return out;
  }
  const YAML::Node seq = node_[key];
  if (!seq.IsSequence()) {
    fail(key, "must be a list");
  }
  for (std::size_t i = 0; i < seq.size(); ++i) {
    out.emplace_back(seq[i], keyPath(key) + "[" + std::to_string(i) + "]", file_);
  }
  return out;
}

YAML::Node Section::raw(const std::string& key) {
  used_.insert(key);
  return has(key) ? node_[key] : YAML::Node();
}

void Section::finish() const {
  if (!node_ || !node_.IsMap()) {
    return;
  }
  std::string unknown;
  for (const auto& kv : node_) {
    // A key can be a map or a list (`{a: 1}: 2`), which as<std::string>() cannot convert.
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : YAML::Dump(kv.first);
    if (!used_.contains(key)) {
      unknown += (unknown.empty() ? "" : ", ") + keyPath(key);
    }
  }
  if (!unknown.empty()) {
    throw ConfigError(file_ + ": unknown key(s): " + unknown);
  }
}

void Section::deprecated(const std::string& key, const std::string& instead) const {
  std::cerr << file_ << ": " << keyPath(key) << " is deprecated; " << instead << "\n";
}

void Section::fail(const std::string& key, const std::string& what) const {
  throw ConfigError(file_ + ": " + keyPath(key) + ": " + what);
}

std::string yamlQuoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      constexpr std::string_view kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[(static_cast<unsigned char>(c) >> 4) & 0xF];
      out += kHex[static_cast<unsigned char>(c) & 0xF];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace srq::config
