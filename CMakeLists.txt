cmake_minimum_required(VERSION 3.25)
project(posestream VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(POSESTREAM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(POSESTREAM_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
# libFuzzer targets only (clang; scripts/fuzz): tests and benchmarks are off.
option(POSESTREAM_FUZZ "Build the fuzz targets as libFuzzer fuzzers" OFF)

# Warnings as errors on our own targets only (generated protobuf code is exempt).
set(POSESTREAM_WARNINGS -Wall -Wextra -Werror)
# The programs read Abseil flags, whose reads use a fence that ThreadSanitizer
# does not model (GCC's -Wtsan warns); they are read before any thread starts.
set(POSESTREAM_PROGRAM_WARNINGS ${POSESTREAM_WARNINGS})
if(CMAKE_CXX_FLAGS MATCHES "fsanitize=thread")
  list(APPEND POSESTREAM_PROGRAM_WARNINGS -Wno-tsan)
endif()
# The tracker's code may use POPCNT and SSE4 (every x86-64 since 2009), not FMA,
# which would change results. Set empty for an older CPU.
set(POSESTREAM_CORE_ARCH "-march=x86-64-v2" CACHE STRING "Instruction set flags of core/")

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(absl CONFIG REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(ZLIB REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
# The HTTP server of /metrics (server/server_metrics.cc says why not prometheus-cpp's).
pkg_check_modules(MICROHTTPD REQUIRED IMPORTED_TARGET libmicrohttpd)
# The Redis snapshot store's client (server/redis_snapshot_store.cc).
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(server)
add_subdirectory(client)

if(POSESTREAM_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

if(POSESTREAM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(POSESTREAM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
