#include "srq/services/files.hpp"

#include <system_error>

namespace srq::services {
namespace fs = std::filesystem;

bool isRegularFile(const fs::path& path) noexcept {
  std::error_code ec;
  return fs::is_regular_file(path, ec) && !ec;
}

bool isDirectory(const fs::path& path) noexcept {
  std::error_code ec;
  return fs::is_directory(path, ec) && !ec;
}

bool pathExists(const fs::path& path) noexcept {
  std::error_code ec;
  return fs::exists(path, ec) && !ec;
}

std::string resolvePath(const fs::path& base, const std::string& rel) {
  const fs::path p(rel);
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

}  // namespace srq::services
