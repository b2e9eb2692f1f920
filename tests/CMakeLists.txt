include(Catch)
add_executable(lc_tests
  main.cpp
  test_atlas.cpp
  test_scene_loader.cpp
  test_render.cpp
  test_gltf_writer.cpp
  test_gi.cpp
  test_gi_bias.cpp
  test_area_lights.cpp
  test_reference.cpp
  test_path_tracer.cpp
  test_refine.cpp
  test_reference_cache.cpp
  test_vrlm.cpp
  test_session.cpp
  test_codec.cpp
  test_protocol.cpp
  test_prometheus.cpp
  test_server.cpp
  test_directional.cpp
  test_frame_packer.cpp
  test_dilation.cpp
  test_stream_server.cpp
)
if(NOT TARGET lc_h264_decoder)
  message(FATAL_ERROR "the tests decode H.264 with libavcodec: install libavcodec-dev libavutil-dev (./scripts/deps)")
endif()
target_link_libraries(lc_tests PRIVATE lc_cli lc_streaming lc_h264_decoder Catch2::Catch2)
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
foreach(cmd render atlas bake)
  cli_test(${cmd}.help ok "--scene.*--out" ${LC} ${cmd} --help)
endforeach()
cli_test(render.cornell ok "wrote .*cornell.png" ${LC} render --size 96x72 --out ${CLI_OUT}/cornell.png)
# One GPU per process (docs/deploy.md): LIGHTCAST_EGL_DEVICE picks the EGL device, or says why not.
cli_test(render.egl-device ok "EGL: device 0 of [0-9]+ \\(LIGHTCAST_EGL_DEVICE\\)" ${LC} render --size 32x24 --out ${CLI_OUT}/egl-device.png)
set_tests_properties(cli.render.egl-device PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless;LIGHTCAST_EGL_DEVICE=0")
cli_test(error.egl-device fail "LIGHTCAST_EGL_DEVICE=15: this machine has [0-9]+ EGL device" ${LC} render --size 32x24
         --out ${CLI_OUT}/egl-device-bad.png)
set_tests_properties(cli.error.egl-device PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless;LIGHTCAST_EGL_DEVICE=15")
cli_test(render.exr ok "wrote .*cornell.exr"
         ${LC} render --size 32x24 --look-at 0,1,3,0,1,0 --fov 60 --out ${CLI_OUT}/cornell.exr)
cli_test(render.osmesa ok "wrote .*osmesa.png" ${LC} render --gl osmesa --size 32x24 --out ${CLI_OUT}/osmesa.png)
cli_test(render.cli-light ok "2 lights"
         ${LC} render --light "point pos=0,1.5,0.5 intensity=2" --size 32x24 --out ${CLI_OUT}/light.png)
cli_test(atlas.cornell ok "0 overlapping texels"
         ${LC} atlas --lightmap 128 --out ${CLI_OUT}/cornell.gltf --stats ${CLI_OUT}/atlas.json)
cli_test(error.missing-scene fail "nope.gltf: no such file" ${LC} render --scene ${CLI_OUT}/nope.gltf --out ${CLI_OUT}/x.png)
cli_test(error.bad-flag fail "unknown argument '--sise'" ${LC} render --sise 3x3)
# A baked lightmap rendered from its file: the size comes from the EXR (no --lightmap), and a
# directional bake's gradient file goes with it.
cli_test(render.lightmap-in-directional ok "wrote .*lm48.direction.exr.*wrote .*lm48.png .32x24, camera 'front', gi lightmap"
         sh -c "'${LC}' bake --lightmap 48 --voxels 16 --bounces 1 --specular directional --out '${CLI_OUT}/lm48.exr' && '${LC}' render --gi lightmap --lightmap-in '${CLI_OUT}/lm48.exr' --direction-in '${CLI_OUT}/lm48.direction.exr' --size 32x24 --out '${CLI_OUT}/lm48.png'")
cli_test(error.bad-specular fail "--specular: specular mode 'sideways': expected view or directional"
         ${LC} render --specular sideways --out ${CLI_OUT}/x.png)
cli_test(error.missing-out fail "--out is required" ${LC} render)
cli_test(error.bad-light fail "unknown type 'lamp'" ${LC} render --light "lamp pos=1" --out ${CLI_OUT}/x.png)
cli_test(error.bad-camera fail "--camera-index 7: the scene has 1 camera" ${LC} render --camera-index 7 --out ${CLI_OUT}/x.png)
cli_test(bake.cornell ok "wrote .*lm.exr .* 0 NaN texels"
         ${LC} bake --lightmap 64 --voxels 32 --bounces 2 --out ${CLI_OUT}/lm.exr --preview ${CLI_OUT}/lm.png
         --stats ${CLI_OUT}/bake.json --atlas-out ${CLI_OUT}/baked.gltf)
cli_test(bake.reference ok "wrote .*ref.exr .32x32 reference, [0-9]+ valid texels, 8 spp"
         ${LC} bake --reference --no-reference-cache --lightmap 32 --spp 8 --max-bounces 4 --seed 3 --out ${CLI_OUT}/ref.exr
         --preview ${CLI_OUT}/ref.png --stats ${CLI_OUT}/ref.json)
cli_test(error.bad-spp fail "--spp 0: expected an integer" ${LC} bake --reference --spp 0 --out ${CLI_OUT}/x.exr)
cli_test(error.bad-seed fail "--seed x1: expected a non-negative integer"
         ${LC} bake --reference --seed x1 --out ${CLI_OUT}/x.exr)
cli_test(render.gi-lightmap ok "gi lightmap"
         ${LC} render --gi lightmap --lightmap 64 --voxels 32 --size 48x36 --out ${CLI_OUT}/gi-lightmap.png)
cli_test(render.gi-screen-vct ok "gi screen-vct"
         ${LC} render --gi screen-vct --aov indirect --lightmap 64 --voxels 32 --size 48x36 --out ${CLI_OUT}/gi-vct.png)
cli_test(bench.error.map ok "wrote .*errmap.exr .signed relative error.*wrote .*errmap.png .32x24"
         sh -c "'${LC}' bake --lightmap 32 --voxels 16 --bounces 2 --out '${CLI_OUT}/errmap-vct.exr' && '${LC}' bake --reference --no-reference-cache --lightmap 32 --spp 4 --max-bounces 2 --out '${CLI_OUT}/errmap-ref.exr' && '${LC}' bench error --vct '${CLI_OUT}/errmap-vct.exr' --reference '${CLI_OUT}/errmap-ref.exr' --map '${CLI_OUT}/errmap.exr' && '${LC}' render --gi lightmap --lightmap-in '${CLI_OUT}/errmap.exr' --aov irradiance --size 32x24 --out '${CLI_OUT}/errmap.png'")
cli_test(error.map-png fail "--map x.png: the map is a lightmap, write it as .exr"
         ${LC} bench error --vct ${CLI_OUT}/a.exr --reference ${CLI_OUT}/b.exr --map x.png)
cli_test(error.direction-pair fail "--vct-direction and --reference-direction go together"
         ${LC} bench error --vct ${CLI_OUT}/a.exr --reference ${CLI_OUT}/b.exr --vct-direction ${CLI_OUT}/c.exr)
cli_test(error.direction-scene fail "--vct-direction needs --scene"
         ${LC} bench error --vct ${CLI_OUT}/a.exr --reference ${CLI_OUT}/b.exr --vct-direction ${CLI_OUT}/c.exr
         --reference-direction ${CLI_OUT}/d.exr)
cli_test(error.bad-gi fail "--gi magic: expected none, lightmap or screen-vct" ${LC} render --gi magic --out ${CLI_OUT}/x.png)
cli_test(error.bad-voxels fail "--voxels must be a power of two" ${LC} bake --voxels 100 --out ${CLI_OUT}/x.exr)
cli_test(error.bad-cone-step fail "--cone-step must be between 0.1 and 2" ${LC} bake --cone-step 5 --out ${CLI_OUT}/x.exr)
foreach(mode vrlm cloud-baking)
  cli_test(session.${mode} ok "wrote .*frames.csv.*12 frames"
           ${LC} session --script ${CMAKE_CURRENT_SOURCE_DIR}/data/session_small.json --mode ${mode}
           --lightmap 64 --voxels 32 --client-size 64x36 --fill-rows 16 --out ${CLI_OUT}/session-${mode})
endforeach()
cli_test(serve.help ok "--scene.*--port.*--token" ${LC} serve --help)
# Progressive refinement (docs/refinement.md): a bake with both engines, the
# benchmark's curve on a small lightmap, and bad flags.
foreach(engine gpu cpu)
  cli_test(bake.refine-${engine} ok "refined for [0-9.]+ s .${engine} engine.: [0-9.]+ paths per texel.*wrote .*refined-${engine}.exr"
           ${LC} bake --lightmap 32 --voxels 16 --refine-seconds 1 --refine-engine ${engine}
           --out ${CLI_OUT}/refined-${engine}.exr --stats ${CLI_OUT}/refined-${engine}.json)
endforeach()
cli_test(bench.refine ok "refinement .cpu engine. of builtin:cornell at 32.2.*relative RMSE .*results.json"
         ${LC} bench refine --lightmap 32 --voxels 16 --seconds 2 --walk-seconds 1 --refine-engine cpu --spp 32
         --target-rel-se 0 --no-reference-cache --out ${CLI_OUT}/bench-refine)
cli_test(bench.refine.help ok "--seconds.*--refine-ms.*--walk-seconds" ${LC} bench refine --help)
cli_test(error.refine-engine fail "--refine-engine must be auto, gpu or cpu" ${LC} bake --refine-seconds 1 --refine-engine fpga --out ${CLI_OUT}/x.exr)
cli_test(error.refine-ms fail "--refine-ms must be in" ${LC} serve --refine on --refine-ms 0)
cli_test(session.help ok "--script.*--mode" ${LC} session --help)
cli_test(bench.help ok "--move-frames.*--share-frames" ${LC} bench vrlm --help)
cli_test(bench.pixel ok "per-pixel VCT 64x48, 16\\^3 voxels: [0-9.]+ ms with the depth pre-pass, [0-9.]+ ms without.*[0-9.]+ ms with the pre-pass and every empty sample taken \\(skipping them: ratio [0-9.]+.*pixel.json"
         ${LC} bench pixel --sizes 64x48 --voxel-list 16 --frames 1 --lightmap 64 --out ${CLI_OUT}/bench-pixel)
cli_test(bench.vrlm ok "camera only .*idle marked texels 0"
         ${LC} bench vrlm --lightmap 64 --voxels 32 --client-size 96x54 --move-frames 6 --idle-frames 3
         --share-frames 12 --fill-rows 32 --out ${CLI_OUT}/bench-vrlm)
cli_test(bench.stream ok "what the codecs do to the picture \\(SSIM against the unencoded one\\): pixel stream [01]\\.[0-9]+ \\(crf 18\\), lightmap stream [01]\\.[0-9]+ \\(crf 18, view layout\\).*lightmap stream .* kbit/s.*server time per frame with 2 client"
         ${LC} bench stream --lightmap 64 --voxels 32 --move-frames 4 --idle-frames 2 --clients 1,2
         --client-size 96x54 --out ${CLI_OUT}/bench-stream)
# Directional: the pictures' specular from the decoded gradient, its half coded coarser.
cli_test(bench.stream-directional ok "lightmap stream [01]\\.[0-9]+ \\(crf 18, directional layout\\).*directional streams: [0-9]+ kbit/s"
         ${LC} bench stream --lightmap 64 --voxels 32 --move-frames 4 --idle-frames 2 --clients 1 --streams directional
         --specular directional --direction-qp 6 --client-size 96x54 --out ${CLI_OUT}/bench-stream-directional)
cli_test(error.direction-qp fail "--direction-qp must be in -51..51" ${LC} serve --direction-qp 70)
cli_test(error.hold-out-of-view fail "--hold-out-of-view must be on or off" ${LC} serve --hold-out-of-view maybe)
cli_test(error.hold-bounces fail "--hold-bounces must be on or off" ${LC} serve --hold-bounces maybe)
cli_test(error.mark-reuse fail "--mark-reuse -1: expected 0 to 16 depth-map pixels" ${LC} bench vrlm --mark-reuse -1)
cli_test(error.mark-cull fail "--mark-cull must be on or off" ${LC} bench vrlm --mark-cull maybe)
cli_test(error.pixel-crf fail "--crf and --pixel-crf take x264 CRF values 0..51"
         ${LC} bench stream --pixel-crf 60 --out ${CLI_OUT}/x)
cli_test(error.quantizer fail "--quantizer must be steady or adaptive" ${LC} bench stream --quantizer fixed --out ${CLI_OUT}/x)
cli_test(error.bad-session fail "session_missing.json: cannot read"
         ${LC} session --script ${CLI_OUT}/session_missing.json --out ${CLI_OUT}/x)
# Reliability (docs/reliability.md): a short soak of a real server under
# churning, misbehaving clients; a fault that stops serving exits 3; TLS
# files that cannot be read are a clear error.
cli_test(bench.soak ok "0 crashes.*0 wrong close codes, 0 wrong and 0 missing log lines.*SIGTERM: exit 0.*all checks passed"
         ${LC} bench soak --clients 16 --minutes 0.5 --lifetime 2,8 --out ${CLI_OUT}/bench-soak)
cli_test(bench.soak.help ok "SIGTERM.*--clients.*--minutes" ${LC} bench soak --help)
cli_test(error.serve-tls-missing fail "nope.pem: cannot read"
         ${LC} serve --lightmap 32 --voxels 16 --port 0 --tls-cert ${CLI_OUT}/nope.pem --tls-key ${CLI_OUT}/nope.pem)
cli_test(error.serve-tls-half fail "--tls-cert and --tls-key go together" ${LC} serve --tls-cert x.pem)
cli_test(error.serve-origin fail "--allow-origin example.com: expected scheme://host" ${LC} serve --allow-origin example.com)
add_test(NAME cli.serve.gpu-lost
         COMMAND ${CMAKE_COMMAND} -DEXPECT=fail -DREGEX=GPU.context.was.lost.*restart -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.cmake
                 -- ${LC} serve --lightmap 32 --voxels 16 --port 0)
set_tests_properties(cli.serve.gpu-lost PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless;LIGHTCAST_FAULTS=gl-context-lost@5")
# serve's default scene folder under /tmp goes when it exits.
add_test(NAME cli.serve.scene-dir-removed COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/serve_scene_dir.sh ${LC})
set_tests_properties(cli.serve.scene-dir-removed PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless"
                     PASS_REGULAR_EXPRESSION "served and removed on SIGTERM: ok" TIMEOUT 300)
cli_test(error.bad-backend fail "unknown GL backend 'vulkan'" ${LC} render --gl vulkan --out ${CLI_OUT}/x.png)

# A real window: GLFW under Xvfb.
find_program(XVFB_RUN xvfb-run)
if(XVFB_RUN)
  cli_test(render.glfw-xvfb ok "wrote .*glfw.png"
           ${XVFB_RUN} -a -s "-screen 0 640x480x24" ${LC} render --gl glfw --size 64x48 --out ${CLI_OUT}/glfw.png)
endif()
# Under the sanitizers, the X11/GLX libraries behind GLFW leak a little at
# exit with stacks LeakSanitizer cannot unwind (no frame pointers there), so
# nothing can be suppressed by name: the window tests check memory errors
# only (docs/reliability.md).
set(LC_WINDOW_TEST_ENV "EGL_PLATFORM=surfaceless")
if(LC_SANITIZE)
  set(LC_WINDOW_TEST_ENV "EGL_PLATFORM=surfaceless;ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
if(XVFB_RUN)
  set_tests_properties(cli.render.glfw-xvfb PROPERTIES ENVIRONMENT "${LC_WINDOW_TEST_ENV}")
endif()

# lightcast-studio (apps/studio, docs/studio.md): help, a clear error for a bad
# scene, the headless export, and the window itself under Xvfb: a few frames,
# a screenshot of the whole window, and --check (the PNG as written is not
# blank, the 3D view has content, and ImGui drew every panel that frame).
if(TARGET lightcast-studio)
  set(STUDIO $<TARGET_FILE:lightcast-studio>)
  cli_test(studio.help ok "--scene.*--lightmap.*--serve.*--screenshot.*--export" ${STUDIO} --help)
  cli_test(studio.error.missing-scene fail "lightcast-studio: .*nope.gltf: no such file"
           ${STUDIO} --scene ${CLI_OUT}/nope.gltf)
  cli_test(studio.error.screenshot-needs-frames fail "--screenshot and --check need --frames N"
           ${STUDIO} --screenshot ${CLI_OUT}/x.png)
  add_test(NAME studio.export-full-disk COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/export_full_disk.sh ${STUDIO})
  set_tests_properties(studio.export-full-disk PROPERTIES ENVIRONMENT "EGL_PLATFORM=surfaceless"
                       PASS_REGULAR_EXPRESSION "clear error, earlier export intact")
  cli_test(studio.export ok "exported .*lightmap.exr, lightmap.png, scene.gltf \\(64x64, [0-9]+ valid texels, 0 NaN texels"
           ${STUDIO} --lightmap 64 --voxels 32 --export ${CLI_OUT}/studio-export)
  set_tests_properties(cli.studio.export PROPERTIES FIXTURES_SETUP studio_export)
  # The export in three.js (applyStaticLightmap) against the native client with the same EXR.
  cli_test(compare.three-static-export ok "native vs three.js: SSIM 0.9[5-9]"
           ${LC} compare --client three --static ${CLI_OUT}/studio-export --voxels 32 --size 320x240
           --out ${CLI_OUT}/compare-three-static)
  set_tests_properties(cli.compare.three-static-export PROPERTIES FIXTURES_REQUIRED studio_export)
  if(XVFB_RUN)
    cli_test(studio.xvfb ok "panels drawn: Scene, Session, Lightmap, Markmap, TSG, Voxels, Timing, View.*check passed"
             ${XVFB_RUN} -a -s "-screen 0 1280x720x24" ${STUDIO} --lightmap 64 --voxels 32 --size 1280x720
             --frames 10 --screenshot ${CLI_OUT}/studio.png --check)
    set_tests_properties(cli.studio.xvfb PROPERTIES ENVIRONMENT "${LC_WINDOW_TEST_ENV}")
  endif()
endif()

# The web page in a real browser (headless Debian chromium via playwright-core,
# installed by scripts/deps into tests/web/node_modules) against a real server,
# and the native-vs-web comparison on the built-in scene.
find_program(NODE node)
if(NOT NODE)
  set(NODE node)   # the tests then fail with a clear "not found": run ./scripts/deps
endif()
add_test(NAME browser.page COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/page_test.mjs ${LC})
set_tests_properties(browser.page PROPERTIES TIMEOUT 300 ENVIRONMENT "EGL_PLATFORM=surfaceless")
# The page over https + wss with a self-signed certificate (openssl makes it).
add_test(NAME browser.tls COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/tls_test.mjs ${LC})
set_tests_properties(browser.tls PROPERTIES TIMEOUT 300 ENVIRONMENT "EGL_PLATFORM=surfaceless"
                     PASS_REGULAR_EXPRESSION "all TLS checks passed")
cli_test(compare.cornell ok "native vs web: SSIM 0.9[7-9]"
         ${LC} compare --lightmap 128 --voxels 64 --size 320x240 --out ${CLI_OUT}/compare)
cli_test(compare.help ok "--out.*--size" ${LC} compare --help)
# From behind the back wall: its material is single-sided, so every client culls it (as glTF
# says) and shows the room; a client drawing both faces shows the wall's back (SSIM ~0.69).
cli_test(compare.back-faces-culled ok "native vs web: SSIM 0.9[7-9]"
         ${LC} compare --lightmap 128 --voxels 64 --size 320x240 --look-at 0.3,1.2,-3.2,0,0.8,0
         --out ${CLI_OUT}/compare-back-faces)
# The three.js integration (web/three/) and its example (/examples/three/): stream behaviour in
# Chromium, and its pictures against the native client: streamed (view and directional
# specular) and a studio export loaded as a static lightmap (docs/three.md).
add_test(NAME browser.three COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/three_test.mjs ${LC})
set_tests_properties(browser.three PROPERTIES PASS_REGULAR_EXPRESSION "all three.js checks passed"
                     ENVIRONMENT "EGL_PLATFORM=surfaceless")
add_test(NAME browser.docs-three COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/three_app_test.mjs ${LC})
set_tests_properties(browser.docs-three PROPERTIES PASS_REGULAR_EXPRESSION "the docs/three.md walkthrough works"
                     ENVIRONMENT "EGL_PLATFORM=surfaceless")
# Two scenes behind one nginx (scripts/serve-many, docs/deploy.md); skipped without nginx.
add_test(NAME browser.nginx COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/nginx_test.mjs ${LC})
set_tests_properties(browser.nginx PROPERTIES PASS_REGULAR_EXPRESSION "all nginx checks passed" SKIP_RETURN_CODE 77
                     ENVIRONMENT "EGL_PLATFORM=surfaceless")
cli_test(compare.three-cornell ok "native vs three.js: SSIM 0.9[5-9]"
         ${LC} compare --client three --lightmap 128 --voxels 64 --size 320x240 --out ${CLI_OUT}/compare-three)
cli_test(compare.three-back-faces-culled ok "native vs three.js: SSIM 0.9[5-9]"
         ${LC} compare --client three --lightmap 128 --voxels 64 --size 320x240 --look-at 0.3,1.2,-3.2,0,0.8,0
         --out ${CLI_OUT}/compare-three-back-faces)
cli_test(compare.three-glossy-directional ok "native vs three.js: SSIM 0.9[5-9]"
         ${LC} compare --client three --scene builtin:cornell-glossy --specular directional --lightmap 128 --voxels 64
         --size 320x240 --out ${CLI_OUT}/compare-three-directional)
# One shared scene too, where ../shared is there (the suite itself needs only built-in scenes):
# the shared Cornell box, lit by its emissive quad alone.
set(SHARED_CORNELL_BOX ${CMAKE_SOURCE_DIR}/../shared/scenes/cornell-box/CornellBox-Original.gltf)
if(EXISTS ${SHARED_CORNELL_BOX})
  cli_test(compare.three-shared-cornell-box ok "native vs three.js: SSIM 0.9[5-9]"
           ${LC} compare --client three --scene ${SHARED_CORNELL_BOX} --lightmap 128 --voxels 64 --size 320x240
           --out ${CLI_OUT}/compare-three-shared-box)
endif()
cli_test(compare.error.static-needs-three fail "--static needs --client three"
         ${LC} compare --static ${CLI_OUT} --out ${CLI_OUT}/compare-bad)
# Directional specular: two pages at two cameras open at once, served by one stream, each
# evaluating the specular part for its own eye (the glossy box), each against the native client.
cli_test(compare.directional-two-pages ok
         "native vs web: SSIM 0.9[7-9].*native vs web \\(page 2\\): SSIM 0.9[7-9].*over 2 page"
         ${LC} compare --scene builtin:cornell-glossy --specular directional --lightmap 128 --voxels 64 --size 320x240
         --second-look-at 0.8,1.2,2.5,-0.3,0.6,0 --out ${CLI_OUT}/compare-directional)
# Experiment benchmarks (apps/lightcast/cmd_bench_{sweep,views,all}.cpp): help, a bad list, and the
# whole suite at tiny sizes on builtin:cornell (a few seconds here).
cli_test(bench.sweep.help ok "--voxels LIST.*--crf LIST.*--reference" ${LC} bench sweep --help)
cli_test(bench.views.help ok "--views N.*--specular-paths N.*--lightmap-in" ${LC} bench views --help)
# The specular part's path-traced truth (trace_specular_caps), tiny: one view, 16 paths a pixel.
cli_test(bench.views.specular-truth ok
         "against the path-traced specular \\(16 paths/pixel.*rel\\. RMSE lightmap [0-9.]+, per-pixel cones [0-9.]+"
         ${LC} bench views --scene builtin:cornell-glossy --specular directional --lightmap 64 --voxels 32 --views 1
         --size 64x36 --specular-paths 16 --out ${CLI_OUT}/views-truth)
cli_test(bench.all.specular-truth ok "against the path-traced specular: combined SSIM min 0\\.[0-9]+ \\(lightmap\\)"
         ${LC} bench all --quick --benches views --specular-paths 8 --out ${CLI_OUT}/bench-all-truth)
# A baked (here: refined for 1 s) directional lightmap scored against the truth; its size sets --lightmap.
cli_test(bench.views.lightmap-in ok "refined for.*against the path-traced specular: combined SSIM min 0\\.[0-9]+ \\(lightmap\\)"
         sh -c "'${LC}' bake --scene builtin:cornell-glossy --lightmap 48 --voxels 16 --specular directional --refine-seconds 1 --out '${CLI_OUT}/lm48-refined.exr' && '${LC}' bench views --scene builtin:cornell-glossy --specular directional --voxels 16 --views 1 --size 48x27 --specular-paths 8 --lightmap-in '${CLI_OUT}/lm48-refined.exr' --direction-in '${CLI_OUT}/lm48-refined.direction.exr' --out '${CLI_OUT}/views-lightmap-in'")
cli_test(bench.views.error.lightmap-in-view fail "--lightmap-in needs --specular directional"
         ${LC} bench views --lightmap-in x.exr --direction-in y.exr --out ${CLI_OUT}/x)
cli_test(bench.views.error.direction-alone fail "--direction-in needs --lightmap-in"
         ${LC} bench views --specular directional --direction-in y.exr --out ${CLI_OUT}/x)
# The codec points score the key frame as a client decodes it (libavcodec), one error per CRF.
cli_test(bench.sweep.crf-decoded ok
         "crf 18 .*codec rel\\. RMSE vs the unencoded lightmap 0\\.[0-9]+ \\(decoded key frame\\).*crf 40 .*\\(decoded key frame\\)"
         ${LC} bench sweep --lightmap 32 --default-voxels 16 --voxels none --cones none --cone-steps none --bounces none
         --lightmaps 32 --crf 18,40 --spp 8 --target-rel-se 0 --no-reference-cache --size 48x27 --frames 1
         --out ${CLI_OUT}/sweep-crf)
cli_test(error.bad-sweep-list fail "--cones x: expected an integer" ${LC} bench sweep --cones 4,x --out ${CLI_OUT}/x)
cli_test(bench.all-quick ok "views\\.json.*pareto front.*camera only.*server time per frame.*4 of 4 benchmarks succeeded"
         ${LC} bench all --quick --out ${CLI_OUT}/bench-all)
