// `mapping:` section -> MappingOptions. Key names equal the Options field names.
#include "srq/services/config_mapping.hpp"

#include <string>
#include <vector>

#include "srq/base/errors.hpp"

namespace srq::config {
namespace {

void getVector3(Section& sec, const std::string& key, Eigen::Vector3d& v) {
  if (!sec.has(key)) {
    return;
  }
  std::vector<double> xyz;
  sec.get(key, xyz);
  if (xyz.size() != 3) {
    sec.fail(key, "must be a list of 3 numbers [x, y, z]");
  }
  v = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
}

}  // namespace

void readMappingOptions(Section& sec, mapping::MappingOptions& out) {
  sec.get("parallel_evidence", out.parallel_evidence);
  {
    Section s = sec.child("preprocess");
    mapping::PreprocessOptions& o = out.preprocess;
    s.get("min_range_m", o.min_range_m);
    s.get("max_range_m", o.max_range_m);
    s.get("remove_ego_box", o.remove_ego_box);
    getVector3(s, "ego_box_min_m", o.ego_box_min_m);
    getVector3(s, "ego_box_max_m", o.ego_box_max_m);
    s.get("voxel_leaf_m", o.voxel_leaf_m);
    s.get("remove_ground", o.remove_ground);
    s.get("ground_cell_m", o.ground_cell_m);
    s.get("ground_max_slope", o.ground_max_slope);
    s.get("ground_step_tolerance_m", o.ground_step_tolerance_m);
    s.get("ground_height_threshold_m", o.ground_height_threshold_m);
    s.get("ground_seed_radius_m", o.ground_seed_radius_m);
    s.get("ground_seed_min_depth_m", o.ground_seed_min_depth_m);
    s.get("azimuth_bins", o.azimuth_bins);
    s.finishValid(o);
  }
  {
    Section s = sec.child("octomap");
    mapping::OctoMapOptions& o = out.octomap;
    s.get("resolution_m", o.resolution_m);
    s.get("max_range_m", o.max_range_m);
    s.get("prob_hit", o.prob_hit);
    s.get("prob_miss", o.prob_miss);
    s.get("clamping_min", o.clamping_min);
    s.get("clamping_max", o.clamping_max);
    s.get("occupancy_threshold", o.occupancy_threshold);
    if (s.has("free_space")) {
      std::string mode;
      s.get("free_space", mode);
      if (mode == "range_image") {
        o.free_space = mapping::FreeSpaceMode::kRangeImage;
      } else if (mode == "ray_cast") {
        o.free_space = mapping::FreeSpaceMode::kRayCast;
      } else {
        s.fail("free_space", "must be range_image or ray_cast (got '" + mode + "')");
      }
    }
    s.get("range_image_azimuth_bin_rad", o.range_image_azimuth_bin_rad);
    s.get("range_image_elevation_bin_rad", o.range_image_elevation_bin_rad);
    s.get("range_image_margin_m", o.range_image_margin_m);
    s.finishValid(o);
  }
  {
    Section s = sec.child("visibility");
    mapping::VisibilityOptions& o = out.visibility;
    s.get("size_x_m", o.size_x_m);
    s.get("size_y_m", o.size_y_m);
    s.get("resolution_m", o.resolution_m);
    s.get("height_min_m", o.height_min_m);
    s.get("height_max_m", o.height_max_m);
    s.get("max_range_m", o.max_range_m);
    s.get("pedestrian_height_m", o.pedestrian_height_m);
    s.get("vehicle_height_m", o.vehicle_height_m);
    s.get("degenerate_min_points", o.degenerate_min_points);
    s.get("degenerate_min_azimuth_coverage", o.degenerate_min_azimuth_coverage);
    s.get("min_occluder_area_m2", o.min_occluder_area_m2);
    s.get("closing_radius_cells", o.closing_radius_cells);
    s.finishValid(o);
  }
  sec.finishValid(out);  // the rules across its subsections
}

}  // namespace srq::config
