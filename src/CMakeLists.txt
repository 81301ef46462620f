add_library(triax
  core/sensor.cpp
  core/thermal.cpp
  io/text_table.cpp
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
  io/sections.cpp
  model/ellipsoid.cpp
  model/sphere_grid.cpp
  static/static_detector.cpp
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
  fit/mag_ml.cpp
  fit/mag_planar.cpp
  fit/mag_bounds.cpp
  fit/mag_calibrator.cpp
  fit/gyro_bias.cpp
  fit/gyro_known_turns.cpp
  fit/calibrate.cpp
  fit/thermal_fit.cpp
  quality/residuals.cpp
  quality/evaluate.cpp
  quality/coverage.cpp
  quality/heading_error.cpp
  quality/gravity_field_angle.cpp
  noise/allan.cpp
  noise/second_difference_sum.cpp
  noise/allan_long_factors.cpp
  noise/allan_curve.cpp
  noise/noise_model.cpp
  noise/noise_sim.cpp
  noise/noise_fit.cpp
  sim/simulator.cpp
  sim/thermal_simulator.cpp
  geo/wmm.cpp
  geo/wmm2025_coefficients.cpp
)
add_library(triax::triax ALIAS triax)
# The sanitized build (scripts/sanitize.sh) keeps ASan everywhere but leaves UBSan out of the
# fits: its checks on Ceres' automatic-derivative templates were a third of their compile time,
# and the fits take their input from the readers, which keep both.
option(TRIAX_FITS_WITHOUT_UBSAN "Compile src/fit without UBSan (the sanitized build)" OFF)
if(TRIAX_FITS_WITHOUT_UBSAN)
  file(GLOB fit_sources ${CMAKE_CURRENT_SOURCE_DIR}/fit/*.cpp)
  # Flags of their own: the library's precompiled header (below) is not theirs to use.
  set_source_files_properties(${fit_sources} PROPERTIES COMPILE_OPTIONS -fno-sanitize=undefined
                                                        SKIP_PRECOMPILE_HEADERS ON)
endif()
# Eigen and fmt in nearly every file: parsed once.
target_precompile_headers(triax PRIVATE <Eigen/Dense> <fmt/format.h> <algorithm> <array> <cmath> <optional> <string>
                          <vector>)
# Linked into the Python module too.
set_target_properties(triax PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(triax PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(triax
  PUBLIC Eigen3::Eigen
  PRIVATE Ceres::ceres fmt::fmt nlohmann_json::nlohmann_json FastFloat::fast_float Threads::Threads
          ${TRIAX_LOG_LIBRARIES} $<BUILD_INTERFACE:triax_warnings>)
install(TARGETS triax EXPORT triaxTargets)
