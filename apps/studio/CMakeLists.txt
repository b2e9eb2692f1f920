# lightcast-studio: the GLFW + Dear ImGui authoring tool (docs/studio.md).
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

add_executable(lightcast-studio
  main.cpp
  studio_options.cpp
  studio_app.cpp
  studio_session.cpp
  studio_layout.cpp
  studio_view.cpp
  studio_export.cpp
  orbit_camera.cpp
  timing_history.cpp
  texture_views.cpp
  screenshot.cpp
  panels/panel_util.cpp
  panels/panel_scene.cpp
  panels/panel_session.cpp
  panels/panel_lightmap.cpp
  panels/panel_markmap.cpp
  panels/panel_tsg.cpp
  panels/panel_voxels.cpp
  panels/panel_timing.cpp
)
target_link_libraries(lightcast-studio PRIVATE lc_cli PkgConfig::IMGUI glfw ${CMAKE_DL_LIBS})
target_compile_definitions(lightcast-studio PRIVATE LIGHTCAST_WEB_DIR="${CMAKE_SOURCE_DIR}/web")
