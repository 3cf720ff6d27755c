// Mapping stage on a real KITTI HDL-64 frame against a plain
// OcTree::insertPointCloud of the same non-ground scan, measured in the same run.
//
//   build/<dir>/tests/mapping/srq_mapping_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true
//
// BM_WholeStage: read the .bin + preprocess + OctoMap update + raster, fresh pipeline (one frame).
// BM_WholeStageFused: the same with one pipeline fusing the three KITTI frames in turn.
// BM_WholeStageFusedSerial: BM_WholeStageFused with parallel_evidence off (the baseline).
// BM_PlainInsertPointCloud: octomap::OcTree(0.2).insertPointCloud(non-ground points, origin, 50 m)
//   of frame 0's non-ground points (our ground removal, no voxel grid: ~15k-65k points).
// BM_Preprocess / BM_OctoMapInsert / BM_Raster: the stages of BM_WholeStage on their own
//   (BM_Raster: footprint + per-height evidence rasters for both target heights;
//   BM_Raster2dLineOfSight: the same footprint through the 2D ray caster, for comparison).
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <string>

#include "srq/mapping/cloud_io.hpp"
#include "srq/mapping/mapping_pipeline.hpp"

namespace srq::mapping {
namespace {

std::string kittiFrame(int i) {
  return std::string(SRQ_DATA_DIR) + "/kitti_raw/000000000" + std::to_string(i) + ".bin";
}

MappingOptions benchOptions() {
  MappingOptions o;  // defaults: 0.2 m, 50 m range, 100 m x 100 m raster at 0.2 m
  return o;
}

void BM_WholeStage(benchmark::State& state) {
  const std::string path = kittiFrame(0);
  for (auto _ : state) {
    PointCloud cloud = readCloud(path, CloudFormat::kKitti);
    MappingPipeline pipeline(benchOptions());
    MappingFrameResult r = pipeline.processFrame(cloud, Pose3d::Identity(), Position3d::Zero());
    benchmark::DoNotOptimize(r.cells_visible);
  }
}
BENCHMARK(BM_WholeStage)->Unit(benchmark::kMillisecond);

// One pipeline fusing the three KITTI frames in turn.
void runFused(benchmark::State& state, const MappingOptions& options) {
  MappingPipeline pipeline(options);
  int frame = 0;
  for (auto _ : state) {
    PointCloud cloud = readCloud(kittiFrame(frame), CloudFormat::kKitti);
    MappingFrameResult r = pipeline.processFrame(cloud, Pose3d::Identity(), Position3d::Zero());
    benchmark::DoNotOptimize(r.cells_visible);
    frame = (frame + 1) % 3;
  }
}

void BM_WholeStageFused(benchmark::State& state) { runFused(state, benchOptions()); }
BENCHMARK(BM_WholeStageFused)->Unit(benchmark::kMillisecond);

// BM_WholeStageFused with parallel_evidence off: the evidence after the footprint, one thread.
void BM_WholeStageFusedSerial(benchmark::State& state) {
  MappingOptions o = benchOptions();
  o.parallel_evidence = false;
  runFused(state, o);
}
BENCHMARK(BM_WholeStageFusedSerial)->Unit(benchmark::kMillisecond);

PointCloud nonGroundFrame0() {
  PreprocessOptions o;
  o.voxel_leaf_m = 0.0;  // the full non-ground scan
  return preprocess(readCloud(kittiFrame(0), CloudFormat::kKitti), o);
}

void BM_PlainInsertPointCloud(benchmark::State& state) {
  const PointCloud non_ground = nonGroundFrame0();
  octomap::Pointcloud pc;
  for (const auto& p : non_ground.xyz) {
    pc.push_back(p.x(), p.y(), p.z());
  }
  for (auto _ : state) {
    octomap::OcTree tree(0.2);
    tree.insertPointCloud(pc, octomap::point3d(0, 0, 0), 50.0);
    benchmark::DoNotOptimize(tree.size());
  }
  state.counters["points"] = static_cast<double>(pc.size());
}
BENCHMARK(BM_PlainInsertPointCloud)->Unit(benchmark::kMillisecond);

void BM_Preprocess(benchmark::State& state) {
  const PointCloud cloud = readCloud(kittiFrame(0), CloudFormat::kKitti);
  const MappingOptions o = benchOptions();
  for (auto _ : state) {
    PreprocessResult r =
        preprocessFrame(cloud, Pose3d::Identity(), Position3d::Zero(), o.preprocess);
    benchmark::DoNotOptimize(r.non_ground.xyz.data());
  }
}
BENCHMARK(BM_Preprocess)->Unit(benchmark::kMillisecond);

void BM_OctoMapInsert(benchmark::State& state) {
  const MappingOptions o = benchOptions();
  const PreprocessResult pre =
      preprocessFrame(readCloud(kittiFrame(0), CloudFormat::kKitti), Pose3d::Identity(),
                      Position3d::Zero(), o.preprocess);
  for (auto _ : state) {
    OccupancyMap map(o.octomap);
    InsertStats s = map.insert(pre.non_ground, Position3d::Zero(), pre.ground);
    benchmark::DoNotOptimize(s.end_voxels);
  }
}
BENCHMARK(BM_OctoMapInsert)->Unit(benchmark::kMillisecond);

void BM_OctoMapInsertRayCast(benchmark::State& state) {
  MappingOptions o = benchOptions();
  o.octomap.free_space = FreeSpaceMode::kRayCast;
  const PreprocessResult pre =
      preprocessFrame(readCloud(kittiFrame(0), CloudFormat::kKitti), Pose3d::Identity(),
                      Position3d::Zero(), o.preprocess);
  for (auto _ : state) {
    OccupancyMap map(o.octomap);
    InsertStats s = map.insert(pre.non_ground, Position3d::Zero());
    benchmark::DoNotOptimize(s.end_voxels);
  }
}
BENCHMARK(BM_OctoMapInsertRayCast)->Unit(benchmark::kMillisecond);

void BM_Raster(benchmark::State& state) {
  const MappingOptions o = benchOptions();
  const PreprocessResult pre =
      preprocessFrame(readCloud(kittiFrame(0), CloudFormat::kKitti), Pose3d::Identity(),
                      Position3d::Zero(), o.preprocess);
  OccupancyMap map(o.octomap);
  map.insert(pre.non_ground, Position3d::Zero(), pre.ground);
  const GridGeometry g = GridGeometry::centeredOn(Position2d::Zero(), o.visibility.size_x_m,
                                                  o.visibility.size_y_m, o.visibility.resolution_m);
  for (auto _ : state) {
    std::vector<std::uint8_t> fp =
        obstacleFootprint(map, g, pre.ground_elevation, -1.73, o.visibility);
    cleanFootprint(g, fp, o.visibility);
    std::vector<VisibilityGrid> v = evidenceVisibility(
        g, fp, pre.returns, Position3d::Zero(), pre.ground_elevation, -1.73,
        {o.visibility.pedestrian_height_m, o.visibility.vehicle_height_m}, o.visibility);
    benchmark::DoNotOptimize(v[0].cells.data());
  }
}
BENCHMARK(BM_Raster)->Unit(benchmark::kMillisecond);

// The 2D footprint ray caster (the simulator's fast sensing; the raster before per-height
// evidence), on the same footprint, for comparison with BM_Raster.
void BM_Raster2dLineOfSight(benchmark::State& state) {
  const MappingOptions o = benchOptions();
  const PreprocessResult pre =
      preprocessFrame(readCloud(kittiFrame(0), CloudFormat::kKitti), Pose3d::Identity(),
                      Position3d::Zero(), o.preprocess);
  OccupancyMap map(o.octomap);
  map.insert(pre.non_ground, Position3d::Zero(), pre.ground);
  const GridGeometry g = GridGeometry::centeredOn(Position2d::Zero(), o.visibility.size_x_m,
                                                  o.visibility.size_y_m, o.visibility.resolution_m);
  for (auto _ : state) {
    std::vector<std::uint8_t> fp =
        obstacleFootprint(map, g, pre.ground_elevation, -1.73, o.visibility);
    cleanFootprint(g, fp, o.visibility);
    VisibilityGrid v = computeVisibility(g, fp, Position2d::Zero(), o.visibility);
    benchmark::DoNotOptimize(v.cells.data());
  }
}
BENCHMARK(BM_Raster2dLineOfSight)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace srq::mapping

BENCHMARK_MAIN();
