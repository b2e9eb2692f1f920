find_file(EPOXY_GL_GENERATED epoxy/gl_generated.h PATHS ${EPOXY_INCLUDE_DIRS} /usr/include REQUIRED)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/osmesa_dispatch.cpp
  COMMAND ${CMAKE_COMMAND} -DEPOXY_HEADER=${EPOXY_GL_GENERATED}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/osmesa_dispatch.cpp -P ${CMAKE_SOURCE_DIR}/cmake/gen_osmesa_dispatch.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/cmake/gen_osmesa_dispatch.cmake ${EPOXY_GL_GENERATED}
  COMMENT "Generating the OSMesa dispatch table for libepoxy")

add_library(lc_engine STATIC
  # scene data and loading (no GL)
  log.cpp
  atomic_file.cpp
  fault_injection.cpp
  scene.cpp
  mesh_builder.cpp
  mesh_cleanup.cpp
  gltf_loader.cpp
  gltf_writer.cpp
  builtin_scenes.cpp
  light_spec.cpp
  camera.cpp
  image_io.cpp
  atlas.cpp
  atlas_charts.cpp
  atlas_pack.cpp
  atlas_raster.cpp
  # GL
  gl_context.cpp
  shader.cpp
  stage_timer.cpp
  gpu_scene.cpp
  depth_pass.cpp
  shadow_maps.cpp
  light_set.cpp
  direct_renderer.cpp
  texture_readback.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/osmesa_dispatch.cpp
)
target_include_directories(lc_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(lc_engine PUBLIC
  GLM_FORCE_RADIANS
  GLM_ENABLE_EXPERIMENTAL
  LIGHTCAST_SHADER_DIR="${LIGHTCAST_SHADER_DIR}")
target_link_libraries(lc_engine PUBLIC
  glm::glm nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF tinyexr::tinyexr PkgConfig::STB
  PkgConfig::EPOXY PkgConfig::EGL PkgConfig::OSMESA glfw)
