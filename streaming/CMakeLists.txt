# lc_streaming: what goes to web clients. lightmap_codec = HDR lightmap -> H.264
# (libx264) for WebCodecs, see docs/codec.md; protocol = lightcast.v1 messages
# as pure code, see docs/protocol.md; prometheus_text = what /metrics answers;
# gpu_frame_packer = the codec's frame layout made on the GPU (what a server frame reads back);
# stream_server = HTTP + WebSocket on one port (libwebsockets).
if(NOT TARGET PkgConfig::X264)
  pkg_check_modules(X264 REQUIRED IMPORTED_TARGET GLOBAL x264)
endif()

# The wire protocol is pure code: no x264, no GL, no sockets.
add_library(lc_protocol STATIC protocol.cpp prometheus_text.cpp)
target_include_directories(lc_protocol PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(lc_protocol PUBLIC glm::glm nlohmann_json::nlohmann_json)

add_library(lc_streaming STATIC
  lightmap_codec.cpp
  gpu_frame_packer.cpp
  stream_server.cpp
)
target_link_libraries(lc_streaming PUBLIC lc_engine lc_protocol PkgConfig::X264 websockets_shared)

# h264_decoder: libavcodec, optional (the tests require it; the server and
# ./scripts/run do not): where it is missing, `bench sweep` scores the
# lightmap quantised by the frame layout without the H.264 loss, and `bench
# stream` reports no picture SSIM after the codecs.
pkg_check_modules(AVCODEC IMPORTED_TARGET GLOBAL libavcodec libavutil)
if(AVCODEC_FOUND)
  add_library(lc_h264_decoder STATIC h264_decoder.cpp)
  target_link_libraries(lc_h264_decoder PUBLIC lc_streaming PkgConfig::AVCODEC)
  target_compile_definitions(lc_h264_decoder PUBLIC LC_HAVE_H264_DECODER=1)
endif()
