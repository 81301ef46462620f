# libFuzzer harnesses for every reader and parser (Debian's clang-16, libfuzzer-16-dev),
# with AddressSanitizer and UndefinedBehaviorSanitizer. A project of its own, so that only
# the readers (core and io, no Ceres) are built with clang:
#   CC=clang-16 CXX=clang++-16 cmake -S fuzz -B build-fuzz && cmake --build build-fuzz
# scripts/fuzz.sh builds them and runs each for a bounded time on its seed corpus.
cmake_minimum_required(VERSION 3.20)
project(triax_fuzz CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(FastFloat REQUIRED)
find_package(Threads REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../cmake/triaxLogDependencies.cmake)

set(root ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(sanitizers -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_library(triax_readers STATIC
  ${root}/src/core/error.cpp
  ${root}/src/core/sensor.cpp
  ${root}/src/core/thermal.cpp
  ${root}/src/core/mag_model.cpp
  ${root}/src/io/text_table.cpp
  ${root}/src/io/wide_line_parser.cpp
  ${root}/src/io/file_blocks.cpp
  ${root}/src/io/file_mapping.cpp
  ${root}/src/io/recording.cpp
  ${root}/src/io/atomic_file.cpp
  ${root}/src/io/calibration_json.cpp
  ${root}/src/io/npy.cpp
  ${root}/src/io/median_step.cpp
  ${root}/src/io/byte_source.cpp
  ${root}/src/io/log_stream.cpp
  ${root}/src/io/log_file.cpp
  ${root}/src/io/ulog.cpp
  ${root}/src/io/px4_calibration.cpp
  ${root}/src/io/dataflash.cpp
  ${root}/src/io/rosbag.cpp
  ${root}/src/io/rosbag2.cpp
  ${root}/src/io/mcap.cpp
  ${root}/src/io/ros_message.cpp
  ${root}/src/io/decompress.cpp
  ${root}/src/io/stream_collector.cpp)
target_include_directories(triax_readers PUBLIC ${root}/include ${root}/src)
target_compile_options(triax_readers PRIVATE ${sanitizers})
target_link_libraries(triax_readers PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json FastFloat::fast_float
                      Threads::Threads ${TRIAX_LOG_LIBRARIES})

foreach(harness text_table npy calibration_json log)
  add_executable(fuzz_${harness} fuzz_${harness}.cpp)
  target_compile_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${harness} PRIVATE triax_readers)
endforeach()
