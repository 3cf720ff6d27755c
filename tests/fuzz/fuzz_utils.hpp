#pragma once
// Shared helpers of the libFuzzer targets: the parsers under test take file paths, so inputs are
// written to files in a private per-process directory; multi-file inputs (a YAML plus the files
// it names) are split at a separator line. Only srq's own exceptions count as a clean rejection;
// anything else escapes LLVMFuzzerTestOneInput and libFuzzer reports it as a crash.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "srq/base/errors.hpp"

namespace srq::fuzz {

/// The line that separates the files of a multi-file input ("<file 1>\n%%%%\n<file 2>...").
inline constexpr std::string_view kPartSeparator = "\n%%%%\n";

/// A private directory for this process, made once and removed at exit; in /dev/shm when there is
/// one (every execution writes its input there: memory is faster than a disk).
inline const std::filesystem::path& workDir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    std::string tmpl = (base / "srq-fuzz-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) {
      std::abort();
    }
    static std::filesystem::path made = tmpl;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(made, ec);
    });
    return made;
  }();
  return dir;
}

/// Writes bytes to workDir()/name and returns the path.
inline std::string writeFile(const std::string& name, std::string_view bytes) {
  const std::string path = (workDir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::abort();
  }
  return path;
}

inline std::string_view asView(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Splits the input at kPartSeparator into exactly n parts (missing ones empty, the rest of the
/// input stays in the last part).
inline std::vector<std::string_view> splitParts(std::string_view input, std::size_t n) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < n) {
    const auto at = input.find(kPartSeparator);
    if (at == std::string_view::npos) {
      break;
    }
    parts.push_back(input.substr(0, at));
    input.remove_prefix(at + kPartSeparator.size());
  }
  parts.push_back(input);
  parts.resize(n);
  return parts;
}

/// Runs f; srq::Error (the project's exception hierarchy: a clear rejection naming the input) is
/// the expected outcome for bad input and is swallowed. Any other exception propagates (a bug).
template <typename F>
void expectCleanRejection(F&& f) {
  try {
    f();
  } catch (const srq::Error&) {
  }
}

}  // namespace srq::fuzz
