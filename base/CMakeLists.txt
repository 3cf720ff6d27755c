# srq_base: the value types every module shares - raster geometry and the visibility raster, 2D
# geometry and polylines, poses and point clouds, clocks, the one exception hierarchy. Eigen only,
# so the producer (mapping/) and the consumers (risk/, planning/, services/) depend on it and not
# on each other.
srq_library(srq_base
  SOURCES
    src/grid.cpp
    src/heap.cpp
    src/polyline.cpp
  PUBLIC_DEPS Eigen3::Eigen
)
