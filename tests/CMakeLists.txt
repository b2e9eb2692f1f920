include(Catch)
add_executable(lc_tests
  main.cpp
  test_atlas.cpp
  test_scene_loader.cpp
  test_render.cpp
  test_gltf_writer.cpp
  test_gi.cpp
  test_vrlm.cpp
)
target_link_libraries(lc_tests PRIVATE lc_gi Catch2::Catch2)
target_compile_definitions(lc_tests PRIVATE LIGHTCAST_TEST_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")
# Headless GL for every test: EGL surfaceless on Mesa (llvmpipe) unless the caller chose a platform.
catch_discover_tests(lc_tests PROPERTIES TIMEOUT 600 ENVIRONMENT "EGL_PLATFORM=surfaceless")

# The CLI as a user runs it: help texts, renders, an atlas, and clear errors.
# Each checks the exit status and the output (tests/cli_expect.cmake).
set(CLI_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli)
file(MAKE_DIRECTORY ${CLI_OUT})
function(cli_test name expect regex)
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} -DEXPECT=${expect} -DREGEX=${regex} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.cmake
                   -- ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless")
endfunction()
set(LC $<TARGET_FILE:lightcast>)
cli_test(help ok "render.*atlas" ${LC} --help)
cli_test(no-command fail "usage: lightcast COMMAND" ${LC})
foreach(cmd render atlas)
  cli_test(${cmd}.help ok "--scene.*--out" ${LC} ${cmd} --help)
endforeach()
cli_test(render.cornell ok "wrote .*cornell.png" ${LC} render --size 96x72 --out ${CLI_OUT}/cornell.png)
cli_test(render.exr ok "wrote .*cornell.exr"
         ${LC} render --size 32x24 --look-at 0,1,3,0,1,0 --fov 60 --out ${CLI_OUT}/cornell.exr)
cli_test(render.osmesa ok "wrote .*osmesa.png" ${LC} render --gl osmesa --size 32x24 --out ${CLI_OUT}/osmesa.png)
cli_test(render.cli-light ok "2 lights"
         ${LC} render --light "point pos=0,1.5,0.5 intensity=2" --size 32x24 --out ${CLI_OUT}/light.png)
cli_test(atlas.cornell ok "0 overlapping texels"
         ${LC} atlas --lightmap 128 --out ${CLI_OUT}/cornell.gltf --stats ${CLI_OUT}/atlas.json)
cli_test(error.missing-scene fail "nope.gltf: no such file" ${LC} render --scene ${CLI_OUT}/nope.gltf --out ${CLI_OUT}/x.png)
cli_test(error.bad-flag fail "unknown argument '--sise'" ${LC} render --sise 3x3)
cli_test(error.missing-out fail "--out is required" ${LC} render)
cli_test(error.bad-light fail "unknown type 'lamp'" ${LC} render --light "lamp pos=1" --out ${CLI_OUT}/x.png)
cli_test(error.bad-camera fail "--camera-index 7: the scene has 1 camera" ${LC} render --camera-index 7 --out ${CLI_OUT}/x.png)
cli_test(error.bad-backend fail "unknown GL backend 'vulkan'" ${LC} render --gl vulkan --out ${CLI_OUT}/x.png)

# A real window: GLFW under Xvfb.
find_program(XVFB_RUN xvfb-run)
if(XVFB_RUN)
  cli_test(render.glfw-xvfb ok "wrote .*glfw.png"
           ${XVFB_RUN} -a -s "-screen 0 640x480x24" ${LC} render --gl glfw --size 64x48 --out ${CLI_OUT}/glfw.png)
endif()
