cmake_minimum_required(VERSION 3.25)
project(lightcast LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

# -DLC_SANITIZE=address,undefined builds everything with those sanitizers
# (scripts/sanitize runs the tests so; docs/reliability.md). Any error aborts.
set(LC_SANITIZE "" CACHE STRING "comma-separated -fsanitize= list (e.g. address,undefined); empty: none")
if(LC_SANITIZE)
  add_compile_options(-fsanitize=${LC_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${LC_SANITIZE})
endif()
# -DLC_FUZZ=ON (clang only): coverage for libFuzzer in every library, and the
# fuzz targets of tests/fuzz/ (scripts/fuzz builds and runs them).
option(LC_FUZZ "build the libFuzzer targets (needs clang)" OFF)
if(LC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LC_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyexr REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(glfw3 REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(X264 REQUIRED IMPORTED_TARGET x264)
find_package(libwebsockets CONFIG REQUIRED)
find_package(embree 3 REQUIRED)

# Shaders are read at run time from the source tree (LIGHTCAST_SHADER_DIR
# overrides it), so editing a pass needs no rebuild.
set(LIGHTCAST_SHADER_DIR "${CMAKE_SOURCE_DIR}/shaders")

add_subdirectory(engine)
add_subdirectory(gi)
add_subdirectory(streaming)
add_subdirectory(apps)

include(CTest)
if(BUILD_TESTING)
  # Only the tests need Catch2 (./scripts/run builds without them: -DBUILD_TESTING=OFF).
  find_package(Catch2 REQUIRED)
  add_subdirectory(tests)
endif()
if(BUILD_TESTING OR LC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
