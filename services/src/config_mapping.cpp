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
    SRQ_SECTION_GET(s, o, min_range_m, max_range_m, remove_ego_box);
    getVector3(s, "ego_box_min_m", o.ego_box_min_m);
    getVector3(s, "ego_box_max_m", o.ego_box_max_m);
    SRQ_SECTION_GET(s, o, voxel_leaf_m, remove_ground, ground_cell_m, ground_max_slope,
                    ground_step_tolerance_m, ground_height_threshold_m, ground_seed_radius_m,
                    ground_seed_min_depth_m, azimuth_bins);
    s.finishValid(o);
  }
  {
    Section s = sec.child("octomap");
    mapping::OctoMapOptions& o = out.octomap;
    SRQ_SECTION_GET(s, o, resolution_m, max_range_m, prob_hit, prob_miss, clamping_min,
                    clamping_max, occupancy_threshold);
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
    SRQ_SECTION_GET(s, o, range_image_azimuth_bin_rad, range_image_elevation_bin_rad,
                    range_image_margin_m);
    s.finishValid(o);
  }
  {
    Section s = sec.child("visibility");
    mapping::VisibilityOptions& o = out.visibility;
    SRQ_SECTION_GET(s, o, size_x_m, size_y_m, resolution_m, height_min_m, height_max_m, max_range_m,
                    pedestrian_height_m, vehicle_height_m, behind_obstacle_margin_m,
                    through_obstacle_shadow_m, degenerate_min_points,
                    degenerate_min_azimuth_coverage, min_occluder_area_m2, closing_radius_cells);
    s.finishValid(o);
  }
  sec.finishValid(out);  // the rules across its subsections
}

}  // namespace srq::config
