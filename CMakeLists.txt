cmake_minimum_required(VERSION 3.20)
project(triax VERSION 0.1.0 LANGUAGES CXX)

# C++20 is each target's requirement (target_compile_features), not a global setting.
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRIAX_WERROR "Treat warnings as errors" OFF)
option(TRIAX_BUILD_APPS "Build the command line, triax (the tests and the Python module run its commands)" ON)
option(TRIAX_BUILD_REPORT "Build `triax report` (npm vendors its plotting library at build time)" ON)
option(TRIAX_BUILD_TESTS "Build the test suite" ON)
option(TRIAX_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark)" OFF)
option(TRIAX_PYTHON "Build the Python module (when Python 3 and pybind11 are found)" ON)
# A build from scratch compiles the commands, the tests and the Python module
# in batches of sources, one translation unit each: their headers (CLI11, nlohmann/json,
# gtest, pybind11) are parsed and their inline code compiled once per batch, not once per
# file (the commands build 3.4x faster). The library's layers stay a file at a time (each
# reader and fit keeps its own short names). Slower to rebuild after a change to one file,
# so off unless asked; scripts/build.sh and scripts/sanitize.sh ask.
option(TRIAX_UNITY_BUILD "Compile the commands, tests and Python module in batches (faster from scratch)" OFF)
function(triax_unity_build target)
  if(TRIAX_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 10)
  endif()
endfunction()
if(NOT TRIAX_BUILD_APPS)
  if(TRIAX_BUILD_TESTS OR TRIAX_PYTHON)
    message(STATUS "triax: TRIAX_BUILD_APPS=OFF: the library alone (no tests, no Python module: both run the CLI's commands)")
  endif()
  set(TRIAX_BUILD_TESTS OFF)
  set(TRIAX_PYTHON OFF)
endif()
if(NOT TRIAX_BUILD_REPORT AND TRIAX_BUILD_TESTS)
  message(STATUS "triax: TRIAX_BUILD_REPORT=OFF: no tests (the suite checks the report's pages too)")
  set(TRIAX_BUILD_TESTS OFF)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(FastFloat REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
include(cmake/triaxLogDependencies.cmake)

add_library(triax_warnings INTERFACE)
# -Wconversion: every narrowing or int-to-double conversion said with a cast.
target_compile_options(triax_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wconversion-null
  $<$<BOOL:${TRIAX_WERROR}>:-Werror>)

add_subdirectory(src)
if(TRIAX_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(TRIAX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(TRIAX_PYTHON)
  # Debian's interpreter, which has numpy; not whatever python3 comes first on PATH.
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "triax: Python module not built (Python 3 development files or pybind11 missing)")
  endif()
endif()
if(TRIAX_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(WARNING "triax: TRIAX_BUILD_BENCHMARKS=ON but Google Benchmark is not found (Debian: libbenchmark-dev): "
                    "no benchmarks")
  endif()
endif()

include(CMakePackageConfigHelpers)
include(GNUInstallDirs)
install(DIRECTORY include/triax DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT triaxTargets NAMESPACE triax:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/triax)
configure_package_config_file(cmake/triaxConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/triaxConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/triax)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/triaxConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/triaxConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/triaxConfigVersion.cmake
  cmake/triaxLogDependencies.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/triax)
