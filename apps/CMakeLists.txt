add_library(lc_cli STATIC
  common/cli_args.cpp
  common/scene_setup.cpp
  common/gi_setup.cpp
  common/session.cpp
  common/svg_plot.cpp
)
target_link_libraries(lc_cli PUBLIC lc_gi)

add_executable(lightcast
  lightcast/main.cpp
  lightcast/cmd_render.cpp
  lightcast/cmd_atlas.cpp
  lightcast/cmd_bake.cpp
  lightcast/cmd_session.cpp
  lightcast/cmd_bench.cpp
)
target_link_libraries(lightcast PRIVATE lc_cli)
