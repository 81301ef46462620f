find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(triax_tests
  test_helpers.cpp
  core/two_halves_test.cpp
  core/error_test.cpp
  io/text_table_test.cpp
  io/file_mapping_test.cpp
  io/text_rows_test.cpp
  io/line_fields_test.cpp
  io/wide_line_parser_test.cpp
  io/block_order_test.cpp
  io/npy_test.cpp
  io/sections_test.cpp
  io/median_step_test.cpp
  io/ulog_test.cpp
  io/dataflash_test.cpp
  io/rosbag_test.cpp
  io/mcap_test.cpp
  io/rosbag2_test.cpp
  io/parameter_export_test.cpp
  io/recording_test.cpp
  io/calibration_json_test.cpp
  io/apply_file_test.cpp
  model/ellipsoid_test.cpp
  model/sphere_grid_test.cpp
  static/static_detector_test.cpp
  fit/quadric_scatter_test.cpp
  fit/ellipsoid_li_test.cpp
  fit/merayo_test.cpp
  fit/frosio_test.cpp
  fit/six_position_test.cpp
  fit/gyro_known_turns_test.cpp
  fit/accel_norm_test.cpp
  fit/accel_real_data_test.cpp
  fit/gyro_bias_test.cpp
  fit/mag_alignment_test.cpp
  fit/thermal_fit_test.cpp
  fit/mag_ml_test.cpp
  fit/geometric_rows_test.cpp
  fit/power_sums_test.cpp
  fit/normal_equations_test.cpp
  fit/loss_rho_test.cpp
  fit/sandwich_covariance_test.cpp
  fit/options_validate_test.cpp
  fit/mag_calibrator_test.cpp
  fit/mag_determination_test.cpp
  fit/accel_determination_test.cpp
  fit/imu_determination_test.cpp
  fit/mag_planar_test.cpp
  fit/mag_real_data_test.cpp
  fit/imu_calibration_test.cpp
  quality/evaluate_test.cpp
  compare/compare_methods_test.cpp
  quality/heading_error_test.cpp
  quality/batch_arccos_test.cpp
  quality/kth_smallest_test.cpp
  quality/still_cosines_test.cpp
  quality/gravity_norms_test.cpp
  quality/gravity_field_angle_test.cpp
  quality/still_sample_stream_test.cpp
  sim/simulator_test.cpp
  geo/wmm_test.cpp
  noise/allan_test.cpp
  noise/noise_fit_test.cpp
  noise/allan_curve_test.cpp
  cli/cli_test.cpp
  cli/hostile_input_test.cpp
  cli/log_cli_test.cpp
  cli/export_cli_test.cpp
  cli/thermal_cli_test.cpp
  cli/live_cli_test.cpp
)
target_link_libraries(triax_tests PRIVATE triax::triax Ceres::ceres fmt::fmt GTest::gtest GTest::gtest_main ${TRIAX_LOG_LIBRARIES} triax_warnings)
# gtest, Eigen and fmt in every test: compiled once.
triax_unity_build(triax_tests)
# Batched with its neighbours, GCC 12 at -O3 inlines its std::string sums far enough to
# warn of a memcpy out of bounds that is not there (-Warray-bounds, a false positive of GCC
# 12's libstdc++ strings): a file of its own.
set_source_files_properties(io/ulog_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# The sanitized build (scripts/sanitize.sh) watches the library and the CLI with ASan and UBSan;
# the tests' own sources, which only call them, keep ASan alone: UBSan's checks on gtest's macros
# were a third of the tests' compile time there. They stay at the library's -O1: an inline
# function both instantiate (Eigen's kernels) is linked once, from either, and with the tests
# at -O0 the sanitized tests took two to four times as long.
option(TRIAX_TESTS_LIGHTLY_SANITIZED "Compile the tests' own sources without UBSan (the sanitized build)" OFF)
if(TRIAX_TESTS_LIGHTLY_SANITIZED)
  target_compile_options(triax_tests PRIVATE -fno-sanitize=undefined)
endif()
target_precompile_headers(triax_tests PRIVATE <gtest/gtest.h> <Eigen/Dense> <fmt/format.h> <nlohmann/json.hpp>)
target_include_directories(triax_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(triax_tests PRIVATE
  TRIAX_BINARY="$<TARGET_FILE:triax_cli>"
  TRIAX_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  TRIAX_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(triax_tests triax_cli)
gtest_discover_tests(triax_tests DISCOVERY_TIMEOUT 60)
# Where the processor has AVX-512 the text reader takes most lines four fields at a time
# (src/io/wide_line_parser.cpp); its tests again with that turned off keep the one-field-at-a-
# time path, every other processor's, tested too.
add_test(NAME text_reader_without_avx512
  COMMAND triax_tests --gtest_filter=TextTable*:TextRows*:Recording*:BlockOrder*:LineFields*:WideLineParser*)
set_tests_properties(text_reader_without_avx512 PROPERTIES ENVIRONMENT TRIAX_NO_AVX512=1)

# The report in a real browser: Debian's Chromium driven by playwright-core (installed by
# scripts/test.sh into tests/browser/node_modules). Screenshot and PNGs in build/test-artifacts.
# Where node or Chromium is missing the browser tests are there, and skipped with the reason.
find_program(TRIAX_NODE node)
find_program(TRIAX_CHROMIUM NAMES chromium chromium-browser)
if(TRIAX_NODE AND TRIAX_CHROMIUM)
  set(TRIAX_BROWSER_TESTS ON CACHE INTERNAL "")
else()
  set(TRIAX_BROWSER_TESTS OFF CACHE INTERNAL "")
  set(TRIAX_BROWSER_MISSING "node or chromium is not installed (scripts/install-deps.sh installs both)" CACHE INTERNAL "")
endif()
# triax_browser_test(NAME SCRIPT ARGS...): the test, or its skipping (ctest's exit code 77).
function(triax_browser_test name script)
  if(TRIAX_BROWSER_TESTS)
    add_test(NAME ${name} COMMAND ${TRIAX_NODE} ${PROJECT_SOURCE_DIR}/tests/browser/${script} ${ARGN})
  else()
    add_test(NAME ${name} COMMAND sh -c "echo 'skipped: ${TRIAX_BROWSER_MISSING}'; exit 77")
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
                       ENVIRONMENT "TRIAX_CHROMIUM=${TRIAX_CHROMIUM};PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endfunction()
triax_browser_test(browser_report report.test.mjs $<TARGET_FILE:triax_cli> ${PROJECT_BINARY_DIR}/test-artifacts)
triax_browser_test(browser_live live.test.mjs $<TARGET_FILE:triax_cli> ${PROJECT_BINARY_DIR}/test-artifacts)
triax_browser_test(browser_live_poses live_poses.test.mjs $<TARGET_FILE:triax_cli> ${PROJECT_BINARY_DIR}/test-artifacts)

# The layers hold: quality's include path reaches its own headers and not fit's.
add_test(NAME layers_refuse_upward_includes
  COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER}
          "-DINCLUDES=$<JOIN:$<TARGET_PROPERTY:triax_quality,INCLUDE_DIRECTORIES>,|>"
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layers -P ${CMAKE_CURRENT_SOURCE_DIR}/layers/upward_include.cmake)

# The library's messages name its options, not the command line's flags.
add_test(NAME library_names_no_cli_flags
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layers/no_cli_flags.cmake)
