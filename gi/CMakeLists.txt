add_library(lc_gi STATIC
  voxel_grid.cpp
  texel_gbuffer.cpp
  voxelizer.cpp
  light_injection.cpp
  cone_tracer.cpp
  dilation.cpp
  direction_smoothing.cpp
  bounce.cpp
  dead_reckoning.cpp
  update_scheduler.cpp
  depth_pyramid.cpp
  vrlm_marker.cpp
  lightmap_baker.cpp
  gi_sources.cpp
  area_lights.cpp
  area_light_set.cpp
  reference_tracer.cpp
  lightmap_error.cpp
  reference_cache.cpp
  bvh.cpp
  gpu_path_tracer.cpp
  lightmap_refiner.cpp
  streamed_lightmap.cpp
  cpu_refine_worker.cpp
)
target_link_libraries(lc_gi PUBLIC lc_engine PRIVATE embree)
