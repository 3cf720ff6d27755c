#pragma once
// File-system queries that never throw. The std::filesystem predicates throw filesystem_error
// for a path the OS refuses outright (a name longer than NAME_MAX, a component that is a file),
// which for a path read from a user's file is bad input like any other: these answer false, and
// the caller reports the path by name.

#include <filesystem>
#include <string>

namespace srq::services {

/// True when `path` names a regular file (after symlinks); false on any error.
bool isRegularFile(const std::filesystem::path& path) noexcept;
/// True when `path` names a directory (after symlinks); false on any error.
bool isDirectory(const std::filesystem::path& path) noexcept;
/// True when anything exists at `path`; false on any error.
bool pathExists(const std::filesystem::path& path) noexcept;
/// `rel` read from a file in `base`: absolute paths stay, relative ones are taken from `base`.
std::string resolvePath(const std::filesystem::path& base, const std::string& rel);

}  // namespace srq::services
