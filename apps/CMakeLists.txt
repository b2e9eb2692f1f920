add_library(lc_cli STATIC
  common/cli_args.cpp
  common/scene_setup.cpp
  common/gi_setup.cpp
  common/session.cpp
  common/svg_plot.cpp
  common/png_plot.cpp
  common/render_server.cpp
  common/experiments.cpp
  common/page_runner.cpp
  common/soak_client.cpp
  common/stage_groups.cpp
)
target_link_libraries(lc_cli PUBLIC lc_gi lc_streaming)

add_executable(lightcast
  lightcast/main.cpp
  lightcast/cmd_render.cpp
  lightcast/cmd_atlas.cpp
  lightcast/cmd_bake.cpp
  lightcast/cmd_session.cpp
  lightcast/cmd_bench.cpp
  lightcast/cmd_bench_stream.cpp
  lightcast/cmd_bench_error.cpp
  lightcast/cmd_bench_sweep.cpp
  lightcast/cmd_bench_views.cpp
  lightcast/cmd_bench_all.cpp
  lightcast/cmd_serve.cpp
  lightcast/cmd_compare.cpp
  lightcast/cmd_bench_web.cpp
  lightcast/cmd_bench_soak.cpp
  lightcast/cmd_bench_refine.cpp
  lightcast/cmd_bench_pixel.cpp
)
target_link_libraries(lightcast PRIVATE lc_cli)
if(TARGET lc_h264_decoder)   # bench sweep and bench stream score what the codec loses (streaming/CMakeLists.txt)
  target_link_libraries(lightcast PRIVATE lc_h264_decoder)
endif()
target_compile_definitions(lightcast PRIVATE LIGHTCAST_WEB_DIR="${CMAKE_SOURCE_DIR}/web"
                                            LIGHTCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_subdirectory(studio)
