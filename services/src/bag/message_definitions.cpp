#include "srq/services/bag/message_definitions.hpp"

#include <map>
#include <vector>

namespace srq::bag {
namespace {

struct Def {
  const char* text;
  std::vector<const char*> deps;  ///< nested types, depth first
};

const std::map<std::string, Def>& definitions() {
  static const std::map<std::string, Def> defs = {
      {"builtin_interfaces/Time", {"int32 sec\nuint32 nanosec\n", {}}},
      {"std_msgs/Header",
       {"builtin_interfaces/Time stamp\nstring frame_id\n", {"builtin_interfaces/Time"}}},
      {"geometry_msgs/Point", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/Vector3", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/Quaternion", {"float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n", {}}},
      {"geometry_msgs/Pose",
       {"Point position\nQuaternion orientation\n",
        {"geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/PoseWithCovariance",
       {"Pose pose\nfloat64[36] covariance\n",
        {"geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/Twist", {"Vector3 linear\nVector3 angular\n", {"geometry_msgs/Vector3"}}},
      {"geometry_msgs/TwistWithCovariance",
       {"Twist twist\nfloat64[36] covariance\n", {"geometry_msgs/Twist", "geometry_msgs/Vector3"}}},
      {"geometry_msgs/Transform",
       {"Vector3 translation\nQuaternion rotation\n",
        {"geometry_msgs/Vector3", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/TransformStamped",
       {"std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
        {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Transform",
         "geometry_msgs/Vector3", "geometry_msgs/Quaternion"}}},
      {"sensor_msgs/PointField",
       {"uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n"
        "uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\n"
        "uint8 datatype\nuint32 count\n",
        {}}},
      {"sensor_msgs/PointCloud2",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\n"
        "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
        {"std_msgs/Header", "builtin_interfaces/Time", "sensor_msgs/PointField"}}},
      {"sensor_msgs/Image",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
        "uint8 is_bigendian\nuint32 step\nuint8[] data\n",
        {"std_msgs/Header", "builtin_interfaces/Time"}}},
      {"nav_msgs/MapMetaData",
       {"builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\n"
        "geometry_msgs/Pose origin\n",
        {"builtin_interfaces/Time", "geometry_msgs/Pose", "geometry_msgs/Point",
         "geometry_msgs/Quaternion"}}},
      {"nav_msgs/OccupancyGrid",
       {"std_msgs/Header header\nMapMetaData info\nint8[] data\n",
        {"std_msgs/Header", "builtin_interfaces/Time", "nav_msgs/MapMetaData", "geometry_msgs/Pose",
         "geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"nav_msgs/Odometry",
       {"std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n",
        {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/PoseWithCovariance",
         "geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion",
         "geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist", "geometry_msgs/Vector3"}}},
      {"tf2_msgs/TFMessage",
       {"geometry_msgs/TransformStamped[] transforms\n",
        {"geometry_msgs/TransformStamped", "std_msgs/Header", "builtin_interfaces/Time",
         "geometry_msgs/Transform", "geometry_msgs/Vector3", "geometry_msgs/Quaternion"}}},
      {"srq_msgs/SpeedLimit",
       {"float64 s_start_m\nfloat64 s_end_m\nfloat64 v_max_mps\nstring reason\nfloat64 risk\n",
        {}}},
      {"srq_msgs/SpeedLimits",
       {"std_msgs/Header header\nfloat64 ego_s_m\nfloat64 stop_decel_mps2\n"
        "float64 stop_margin_m\nSpeedLimit[] limits\n",
        {"std_msgs/Header", "builtin_interfaces/Time", "srq_msgs/SpeedLimit"}}},
      {"srq_msgs/SpeedProfile",
       {"std_msgs/Header header\nfloat64[] t_s\nfloat64[] s_m\nfloat64[] v_mps\n"
        "float64[] a_mps2\nfloat64[] j_mps3\nstring termination\nint32 iterations\n"
        "float64 final_cost\nfloat64 max_violation_mps\nbool usable\nstring status\n",
        {"std_msgs/Header", "builtin_interfaces/Time"}}},
  };
  return defs;
}

}  // namespace

std::string messageDefinition(const std::string& type) {
  // "pkg/msg/Name" -> "pkg/Name", the form ros2msg dependency headers use.
  std::string key = type;
  if (const auto p = key.find("/msg/"); p != std::string::npos) {
    key.erase(p, 4);
  }
  const auto& defs = definitions();
  const auto it = defs.find(key);
  if (it == defs.end()) {
    return "";
  }
  std::string out = it->second.text;
  for (const char* dep : it->second.deps) {
    out += std::string(80, '=') + "\nMSG: " + dep + "\n" + defs.at(dep).text;
  }
  return out;
}

}  // namespace srq::bag
