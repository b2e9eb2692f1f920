include(Catch)
add_executable(lc_tests
  main.cpp
  test_atlas.cpp
  test_scene_loader.cpp
  test_render.cpp
)
target_link_libraries(lc_tests PRIVATE lc_engine Catch2::Catch2)
target_compile_definitions(lc_tests PRIVATE LIGHTCAST_TEST_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")
# Headless GL for every test: EGL surfaceless on Mesa (llvmpipe) unless the caller chose a platform.
catch_discover_tests(lc_tests PROPERTIES TIMEOUT 600 ENVIRONMENT "EGL_PLATFORM=surfaceless")
