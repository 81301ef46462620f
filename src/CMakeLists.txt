include(GNUInstallDirs)

# One static library per layer, each linking only the layers below it:
#   core < geo, model, io < static, sim < noise, quality < fit < compare
# A layer's headers are seen by its own sources and by the layers above, through a folder of
# its own in the build tree (build/src/layers/NAME/triax/NAME -> include/triax/NAME); so an
# include that runs upward names a file the compiler cannot find, and the build fails.
# docs/architecture.md draws the house.
set(TRIAX_LAYERS "")
function(triax_layer name)
  cmake_parse_arguments(L "" "" "DEPENDS;SOURCES" ${ARGN})
  set(target triax_${name})
  add_library(${target} STATIC ${L_SOURCES})
  add_library(triax::${name} ALIAS ${target})
  target_compile_features(${target} PUBLIC cxx_std_20)
  set(staged ${CMAKE_CURRENT_BINARY_DIR}/layers/${name})
  file(MAKE_DIRECTORY ${staged}/triax)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/triax/${name} ${staged}/triax/${name} SYMBOLIC)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${staged}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  list(TRANSFORM L_DEPENDS PREPEND triax_)
  target_link_libraries(${target}
    PUBLIC ${L_DEPENDS} Eigen3::Eigen
    PRIVATE Ceres::ceres fmt::fmt nlohmann_json::nlohmann_json FastFloat::fast_float Threads::Threads
            ${TRIAX_LOG_LIBRARIES} $<BUILD_INTERFACE:triax_warnings>)
  # Linked into the Python module too.
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # Eigen and fmt in nearly every file: parsed once, for every layer.
  if(name STREQUAL "core")
    target_precompile_headers(${target} PRIVATE <Eigen/Dense> <fmt/format.h> <algorithm> <array> <cmath> <optional>
                              <string> <vector>)
  else()
    target_precompile_headers(${target} REUSE_FROM triax_core)
  endif()
  install(TARGETS ${target} EXPORT triaxTargets)
  set(TRIAX_LAYERS ${TRIAX_LAYERS} ${target} PARENT_SCOPE)
endfunction()

triax_layer(core
  SOURCES
    core/error.cpp
    core/sensor.cpp
    core/thermal.cpp
    core/mag_model.cpp
    core/two_halves.cpp)
triax_layer(geo
  DEPENDS core
  SOURCES
    geo/wmm.cpp
    geo/wmm2025_coefficients.cpp)
triax_layer(model
  DEPENDS core
  SOURCES
    model/ellipsoid.cpp
    model/sphere_grid.cpp)
triax_layer(io
  DEPENDS core
  SOURCES
    io/text_table.cpp
    io/wide_line_parser.cpp
    io/file_blocks.cpp
    io/file_mapping.cpp
    io/text_rows.cpp
    io/recording.cpp
    io/recording_writer.cpp
    io/apply_file.cpp
    io/sensor_correction.cpp
    io/atomic_file.cpp
    io/calibration_json.cpp
    io/npy.cpp
    io/sensor_stream.cpp
    io/median_step.cpp
    io/byte_source.cpp
    io/log_stream.cpp
    io/log_file.cpp
    io/ulog.cpp
    io/px4_calibration.cpp
    io/dataflash.cpp
    io/rosbag.cpp
    io/rosbag2.cpp
    io/mcap.cpp
    io/ros_message.cpp
    io/decompress.cpp
    io/parameter_export.cpp
    io/export_ardupilot.cpp
    io/export_px4.cpp
    io/export_kalibr.cpp
    io/export_ros.cpp
    io/export_thermal.cpp
    io/stream_collector.cpp
    io/recording_merge.cpp
    io/sections.cpp)
triax_layer(static
  DEPENDS core io
  SOURCES
    static/static_detector.cpp
    static/pose_axes.cpp)
triax_layer(sim
  DEPENDS core io
  SOURCES
    sim/simulator.cpp
    sim/thermal_simulator.cpp)
triax_layer(noise
  DEPENDS core io sim
  SOURCES
    noise/allan.cpp
    noise/second_difference_sum.cpp
    noise/allan_long_factors.cpp
    noise/allan_curve.cpp
    noise/noise_model.cpp
    noise/noise_sim.cpp
    noise/noise_fit.cpp)
triax_layer(quality
  DEPENDS core io model static
  SOURCES
    quality/residuals.cpp
    quality/evaluate.cpp
    quality/coverage.cpp
    quality/heading_error.cpp
    quality/batch_arccos.cpp
    quality/gravity_field_angle.cpp
    quality/gravity_norms.cpp
    quality/still_cosines.cpp
    quality/still_sample_stream.cpp)
triax_layer(fit
  DEPENDS core io model noise quality static
  SOURCES
    fit/method.cpp
    fit/quadric_scatter.cpp
    fit/ellipsoid_li.cpp
    fit/merayo.cpp
    fit/frosio.cpp
    fit/six_position.cpp
    fit/accel_norm.cpp
    fit/accel_poses.cpp
    fit/gyro_rotation.cpp
    fit/mag_alignment.cpp
    fit/imu_calibration.cpp
    fit/dense_lm.cpp
    fit/normal_equations.cpp
    fit/sandwich_covariance.cpp
    fit/mag_ml.cpp
    fit/mag_planar.cpp
    fit/mag_bounds.cpp
    fit/mag_calibrator.cpp
    fit/mag_determination.cpp
    fit/accel_determination.cpp
    fit/imu_determination.cpp
    fit/gyro_bias.cpp
    fit/gyro_known_turns.cpp
    fit/calibrate.cpp
    fit/thermal_fit.cpp)
triax_layer(compare
  DEPENDS core fit io quality static
  SOURCES
    compare/compare_methods.cpp)

# The whole library, for the CLI, the Python module, the tests and users: every layer.
add_library(triax INTERFACE)
add_library(triax::triax ALIAS triax)
target_link_libraries(triax INTERFACE ${TRIAX_LAYERS})
target_include_directories(triax INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(TARGETS triax EXPORT triaxTargets)

# The sanitized build (scripts/sanitize.sh) keeps ASan everywhere but leaves UBSan out of the
# fits: its checks on Ceres' automatic-derivative templates were a third of their compile time,
# and the fits take their input from the readers, which keep both.
option(TRIAX_FITS_WITHOUT_UBSAN "Compile src/fit without UBSan (the sanitized build)" OFF)
if(TRIAX_FITS_WITHOUT_UBSAN)
  # Flags of their own: the library's precompiled header is not theirs to use.
  target_compile_options(triax_fit PRIVATE -fno-sanitize=undefined)
  set_target_properties(triax_fit PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
endif()
