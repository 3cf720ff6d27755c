#include "srq/services/dds/sensor_faults.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

#include "srq/base/errors.hpp"

namespace srq::dds {
namespace {

const std::map<std::string, SensorFaultKind, std::less<>>& kinds() {
  static const std::map<std::string, SensorFaultKind, std::less<>> k = {
      {"drop", SensorFaultKind::kDrop},        {"duplicate", SensorFaultKind::kDuplicate},
      {"swap", SensorFaultKind::kSwap},        {"sparse", SensorFaultKind::kSparse},
      {"half", SensorFaultKind::kHalfAzimuth}, {"stall", SensorFaultKind::kStall}};
  return k;
}

// A whole non-negative decimal number, or nullopt-like -1.
long long wholeNumber(std::string_view s) {
  if (s.empty() || s.size() > 9) {
    return -1;
  }
  long long v = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') {
      return -1;
    }
    v = v * 10 + (c - '0');
  }
  return v;
}

}  // namespace

SensorFault parseSensorFault(std::string_view text) {
  const std::string shown(text.substr(0, 40));
  auto bad = [&](const std::string& what) {
    return ConfigError("--fault '" + shown + "': " + what +
                       " (KIND@FRAME with KIND drop, duplicate, swap, sparse, half or stall; "
                       "stall@FRAME:SECONDS)");
  };
  const auto at = text.find('@');
  if (at == std::string_view::npos) {
    throw bad("no '@'");
  }
  const auto kind = kinds().find(text.substr(0, at));
  if (kind == kinds().end()) {
    throw bad("unknown fault '" + std::string(text.substr(0, std::min<std::size_t>(at, 20))) + "'");
  }
  SensorFault f;
  f.kind = kind->second;
  std::string_view rest = text.substr(at + 1);
  const auto colon = rest.find(':');
  if (colon != std::string_view::npos) {
    if (f.kind != SensorFaultKind::kStall) {
      throw bad("only stall takes :SECONDS");
    }
    const std::string seconds(rest.substr(colon + 1));
    std::size_t used = 0;
    double s = 0.0;
    try {
      s = std::stod(seconds, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != seconds.size() || !std::isfinite(s) || s <= 0.0 || s > 3600.0) {
      throw bad("'" + seconds.substr(0, 20) + "' is not a stall of 0 to 3600 s");
    }
    f.stall_s = s;
    rest = rest.substr(0, colon);
  }
  const long long frame = wholeNumber(rest);
  if (frame < 0) {
    throw bad("'" + std::string(rest.substr(0, 20)) + "' is not a frame number");
  }
  f.frame = static_cast<std::size_t>(frame);
  return f;
}

std::vector<ReplayStep> replaySchedule(std::size_t total, const std::vector<SensorFault>& faults) {
  std::vector<ReplayStep> base(total);
  for (std::size_t k = 0; k < total; ++k) {
    base[k].slot = k;
    base[k].frame = k;
  }
  std::vector<bool> taken(total, false);
  std::vector<int> copies(total, 1);
  auto claim = [&](std::size_t k, const SensorFault& f) {
    if (k >= total) {
      throw ConfigError(
          "--fault at frame " + std::to_string(f.frame) + ": the replay publishes " +
          std::to_string(total) + " frames (0.." + std::to_string(total - 1) +
          (f.kind == SensorFaultKind::kSwap ? "; swap needs the next frame too" : "") + ")");
    }
    if (taken[k]) {
      throw ConfigError("--fault: two faults at frame " + std::to_string(k));
    }
    taken[k] = true;
  };
  for (const SensorFault& f : faults) {
    const std::size_t k = f.frame;
    claim(k, f);
    switch (f.kind) {
      case SensorFaultKind::kDrop:
        base[k].cloud = false;
        break;
      case SensorFaultKind::kDuplicate:
        copies[k] = 2;
        break;
      case SensorFaultKind::kSwap:
        claim(k + 1, f);
        std::swap(base[k].frame, base[k + 1].frame);
        break;
      case SensorFaultKind::kSparse:
        base[k].edit = CloudEdit::kSparse;
        break;
      case SensorFaultKind::kHalfAzimuth:
        base[k].edit = CloudEdit::kHalfAzimuth;
        break;
      case SensorFaultKind::kStall:
        base[k].pause_before_s = f.stall_s;
        break;
    }
  }
  std::vector<ReplayStep> steps;
  steps.reserve(total + faults.size());
  for (std::size_t k = 0; k < total; ++k) {
    for (int c = 0; c < copies[k]; ++c) {
      ReplayStep s = base[k];
      if (c > 0) {
        s.pause_before_s = 0.0;  // the copy follows at once
      }
      steps.push_back(s);
    }
  }
  return steps;
}

srq::PointCloud sparseCloud(const srq::PointCloud& cloud, std::size_t n) {
  srq::PointCloud out;
  const std::size_t m = std::min(n, cloud.size());
  out.xyz.assign(cloud.xyz.begin(), cloud.xyz.begin() + static_cast<std::ptrdiff_t>(m));
  if (cloud.hasIntensity()) {
    out.intensity.assign(cloud.intensity.begin(),
                         cloud.intensity.begin() + static_cast<std::ptrdiff_t>(m));
  }
  return out;
}

srq::PointCloud halfAzimuthCloud(const srq::PointCloud& cloud,
                                 const Eigen::Vector3d& sensor_origin) {
  srq::PointCloud out;
  out.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.xyz[i].cast<double>();
    const double azimuth = std::atan2(p.y() - sensor_origin.y(), p.x() - sensor_origin.x());
    if (azimuth >= 0.0 && azimuth < std::numbers::pi) {
      continue;
    }
    out.xyz.push_back(cloud.xyz[i]);
    if (cloud.hasIntensity()) {
      out.intensity.push_back(cloud.intensity[i]);
    }
  }
  if (!cloud.hasIntensity()) {
    out.intensity.clear();
  }
  return out;
}

}  // namespace srq::dds
