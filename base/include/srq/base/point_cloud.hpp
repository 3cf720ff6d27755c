#pragma once
// The point-cloud value type and the 3D pose type. PCL never appears in a public header of srq;
// clouds cross module boundaries (mapping, the DDS conversions, bags) as this struct.

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <vector>

#include "srq/base/types.hpp"

namespace srq {

/// A 3D point [m] in whatever frame the owning code documents (cloud frame or map frame).
using Point3f = Eigen::Vector3f;

/// A rigid 3D transform; `Pose3d T_map_cloud` maps cloud-frame coordinates into the map frame.
using Pose3d = Eigen::Isometry3d;

/// A lidar point cloud: positions and (optionally) one intensity per point.
struct PointCloud {
  std::vector<Point3f> xyz;      ///< [m] point positions
  std::vector<float> intensity;  ///< [sensor units] same size as xyz, or empty (no intensity)

  std::size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  bool hasIntensity() const { return !intensity.empty() && intensity.size() == xyz.size(); }
  void reserve(std::size_t n) {
    xyz.reserve(n);
    intensity.reserve(n);
  }
};

/// Pose from translation [m] and roll/pitch/yaw [rad]: R = Rz(yaw) * Ry(pitch) * Rx(roll)
/// (ROS/URDF fixed-axis convention).
inline Pose3d poseFromXyzRpy(double x_m, double y_m, double z_m, double roll_rad, double pitch_rad,
                             double yaw_rad) {
  Pose3d pose = Pose3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x_m, y_m, z_m);
  return pose;
}

/// Heading [rad] of a pose: the angle of its x axis projected on the map plane (the yaw of
/// poseFromXyzRpy for |pitch| < 90 deg).
inline double yawOf(const Pose3d& pose) {
  const Eigen::Vector3d forward = pose.linear() * Eigen::Vector3d::UnitX();
  return std::atan2(forward.y(), forward.x());
}

/// Every point mapped through `pose` (intensities copied).
inline PointCloud transformCloud(const PointCloud& cloud, const Pose3d& pose) {
  PointCloud out;
  out.xyz.reserve(cloud.size());
  const Eigen::Matrix3f r = pose.linear().cast<float>();
  const Eigen::Vector3f t = pose.translation().cast<float>();
  for (const auto& p : cloud.xyz) {
    out.xyz.emplace_back(r * p + t);
  }
  out.intensity = cloud.intensity;
  return out;
}

}  // namespace srq
