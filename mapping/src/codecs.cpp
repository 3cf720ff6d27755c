#include "srq/mapping/codecs.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "../plugin/codecs_api.hpp"
#include "srq/base/errors.hpp"

namespace srq::mapping::codecs {
namespace {

namespace fs = std::filesystem;

/// The loaded plugin, or why it could not be loaded (the first use decides, once per process).
struct Loaded {
  const CodecsApi* api = nullptr;
  std::string path;
  std::string error;
};

/// Where the plugin may be, in search order (codecs.hpp).
std::vector<std::string> candidates() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("SRQ_CODECS_PLUGIN"); env != nullptr && *env != '\0') {
    out.emplace_back(env);
    return out;  // an explicit choice is not second-guessed
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    out.push_back((exe.parent_path() / SRQ_CODECS_REL_PATH).lexically_normal().string());
  }
  out.emplace_back(SRQ_CODECS_BUILD_PATH);
  out.emplace_back(SRQ_CODECS_INSTALL_PATH);
  return out;
}

Loaded load() {
  Loaded l;
  std::string tried;
  for (const std::string& path : candidates()) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    // RTLD_LAZY: the ~190 libraries behind the plugin bind only the symbols used (RTLD_NOW
    // would resolve all of them: slower than the start-up this plugin saves). RTLD_LOCAL: they
    // resolve among themselves only.
    void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = dlerror();
      l.error = path + ": cannot load srq's codecs plugin (" + (why != nullptr ? why : "?") + ")";
      return l;
    }
    using Entry = const CodecsApi* (*)();
    // dlsym returns an object pointer; POSIX guarantees it converts to a function pointer.
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "srq_codecs_api"));
    const CodecsApi* api = entry != nullptr ? entry() : nullptr;
    if (api == nullptr || api->version != kCodecsApiVersion || api->imwrite == nullptr ||
        api->imread == nullptr || api->read_pcd == nullptr || api->video_open == nullptr ||
        api->video_write == nullptr || api->video_close == nullptr) {
      l.error = path + ": not srq's codecs plugin of this version (API " +
                std::to_string(kCodecsApiVersion) + ")";
      return l;
    }
    l.api = api;
    l.path = path;
    return l;
  }
  l.error =
      "srq's codecs plugin libsrq_codecs.so (PCD reading, PNG/TIFF images) is missing; "
      "looked at: " +
      tried + " (reinstall srq, or set SRQ_CODECS_PLUGIN to its path)";
  return l;
}

const Loaded& loaded() {
  static const Loaded l = load();
  return l;
}

const CodecsApi& api(const std::string& for_file) {
  if (loaded().api == nullptr) {
    throw IoError(for_file + ": " + loaded().error);
  }
  return *loaded().api;
}

}  // namespace

bool imwrite(const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
  const CodecsApi& a = api(path);
  bool written = false;
  std::string error;
  if (!a.imwrite(path, image, params, &written, &error)) {
    throw IoError(path + ": cannot write image (" + error + ")");
  }
  return written;
}

void imread(const std::string& path, int flags, cv::Mat& out) {
  const CodecsApi& a = api(path);
  std::string error;
  if (!a.imread(path, flags, &out, &error)) {
    throw IoError(path + ": cannot read image (" + error + ")");
  }
}

int readPcd(const std::string& path, pcl::PCLPointCloud2& blob, std::string& error) {
  return api(path).read_pcd(path, &blob, &error);
}

VideoWriter::VideoWriter(const std::string& path, double fps, int width, int height) : path_(path) {
  std::string error;
  handle_ = api(path).video_open(path, fps, width, height, &error);
  if (handle_ == nullptr) {
    throw IoError(path + ": cannot write video (" + error + ")");
  }
}

VideoWriter::~VideoWriter() { close(); }

void VideoWriter::write(const cv::Mat& bgr) {
  if (handle_ == nullptr) {
    throw IoError(path_ + ": video already closed");
  }
  std::string error;
  if (!api(path_).video_write(handle_, bgr, &error)) {
    throw IoError(path_ + ": cannot write a video frame (" + error + ")");
  }
}

void VideoWriter::close() {
  if (handle_ != nullptr) {
    loaded().api->video_close(handle_);
    handle_ = nullptr;
  }
}

std::string pluginPath() {
  (void)api("srq codecs plugin");
  return loaded().path;
}

}  // namespace srq::mapping::codecs
