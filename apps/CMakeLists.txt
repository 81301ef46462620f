# The report's plotting library, vendored from the npm registry at build time (npm checks
# the tarball against the registry's integrity hash) and compiled into the binary. Without
# TRIAX_BUILD_REPORT, `triax report` says how it was built instead, and npm is not needed.
set(TRIAX_REPORT_FILES "")
if(TRIAX_BUILD_REPORT)
set(TRIAX_UPLOT_VERSION 1.6.32)
find_program(TRIAX_NPM npm)
if(NOT TRIAX_NPM)
  message(FATAL_ERROR "triax: npm is needed to vendor uPlot ${TRIAX_UPLOT_VERSION} for `triax report` "
                      "(scripts/install-deps.sh installs it)")
endif()
set(TRIAX_VENDOR_DIR ${CMAKE_CURRENT_BINARY_DIR}/vendor)
set(TRIAX_UPLOT_DIST ${TRIAX_VENDOR_DIR}/package/dist)
file(MAKE_DIRECTORY ${TRIAX_VENDOR_DIR})
add_custom_command(
  OUTPUT ${TRIAX_UPLOT_DIST}/uPlot.iife.min.js ${TRIAX_UPLOT_DIST}/uPlot.min.css
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TRIAX_VENDOR_DIR}
  COMMAND ${TRIAX_NPM} pack uplot@${TRIAX_UPLOT_VERSION} --silent --pack-destination ${TRIAX_VENDOR_DIR}
  COMMAND ${CMAKE_COMMAND} -E tar xzf ${TRIAX_VENDOR_DIR}/uplot-${TRIAX_UPLOT_VERSION}.tgz
  WORKING_DIRECTORY ${TRIAX_VENDOR_DIR}
  COMMENT "Vendoring uPlot ${TRIAX_UPLOT_VERSION} from the npm registry"
  VERBATIM)
set(TRIAX_REPORT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/triax/report)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp ${CMAKE_CURRENT_BINARY_DIR}/report_assets.hpp
  COMMAND ${CMAKE_COMMAND} -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR} -DUPLOT_VERSION=${TRIAX_UPLOT_VERSION}
          -DUPLOT_JS=${TRIAX_UPLOT_DIST}/uPlot.iife.min.js -DUPLOT_CSS=${TRIAX_UPLOT_DIST}/uPlot.min.css
          -DREPORT_JS=${TRIAX_REPORT_SOURCES}/report.js -DREPORT_CSS=${TRIAX_REPORT_SOURCES}/report.css
          -P ${TRIAX_REPORT_SOURCES}/embed_assets.cmake
  DEPENDS ${TRIAX_UPLOT_DIST}/uPlot.iife.min.js ${TRIAX_UPLOT_DIST}/uPlot.min.css ${TRIAX_REPORT_SOURCES}/report.js
          ${TRIAX_REPORT_SOURCES}/report.css ${TRIAX_REPORT_SOURCES}/embed_assets.cmake
  COMMENT "Embedding the report's assets"
  VERBATIM)
set(TRIAX_REPORT_FILES
  triax/cmd_report.cpp
  triax/report/report_data.cpp
  triax/report/html_page.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
else()
  set(TRIAX_REPORT_FILES triax/cmd_report_absent.cpp)
endif()

# The commands as a library: the executable's main and the Python module's run_command
# (fleet calibration runs `triax calibrate` in process) share them.
add_library(triax_commands STATIC
  triax/run_cli.cpp
  triax/output_streams.cpp
  triax/cli_common.cpp
  triax/cli_words.cpp
  triax/cmd_static.cpp
  triax/cmd_inspect.cpp
  triax/cmd_convert.cpp
  triax/cmd_export.cpp
  triax/export_step.cpp
  triax/cmd_calibrate.cpp
  triax/calibration_summary.cpp
  triax/cmd_live.cpp
  triax/line_source.cpp
  triax/live_view.cpp
  triax/live_magnetometer.cpp
  triax/live_accelerometer.cpp
  triax/live_sensor.cpp
  triax/live_poses.cpp
  triax/live_imu.cpp
  triax/live_server.cpp
  triax/live_page.cpp
  triax/cmd_calibrate_imu.cpp
  triax/cmd_calibrate_thermal.cpp
  triax/mag_flags.cpp
  triax/field_angle_check.cpp
  triax/flag_scope.cpp
  triax/cmd_apply.cpp
  triax/cmd_evaluate.cpp
  triax/cmd_compare.cpp
  triax/cmd_simulate.cpp
  triax/cmd_demo.cpp
  triax/cmd_allan.cpp
  ${TRIAX_REPORT_FILES}
)
set_target_properties(triax_commands PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(triax_commands PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/triax)
target_compile_definitions(triax_commands PUBLIC TRIAX_WITH_REPORT=$<BOOL:${TRIAX_BUILD_REPORT}>)
target_link_libraries(triax_commands PUBLIC triax::triax CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      PRIVATE triax_warnings)
# Every command includes CLI11, nlohmann/json, fmt and Eigen: compiled once, not per command
# (they were three quarters of each command's compile time).
triax_unity_build(triax_commands)
target_precompile_headers(triax_commands PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <Eigen/Core>)

add_executable(triax_cli triax/main.cpp)
set_target_properties(triax_cli PROPERTIES OUTPUT_NAME triax RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(triax_cli PRIVATE triax_commands triax_warnings)
option(TRIAX_STATIC_DEPENDENCIES
       "Link the command line's C and C++ dependencies from their static archives where the system has them" ON)
if(TRIAX_STATIC_DEPENDENCIES)
  include(${PROJECT_SOURCE_DIR}/cmake/triaxStaticDependencies.cmake)
  triax_static_dependencies(static_link)
  if(static_link)
    # The layers' archives in the group too, so that what they call is found in it; the
    # shared libraries that then go unused are not loaded (--as-needed).
    get_target_property(layers triax INTERFACE_LINK_LIBRARIES)
    set(layer_archives "")
    foreach(layer IN LISTS layers)
      list(APPEND layer_archives $<TARGET_FILE:${layer}>)
    endforeach()
    list(INSERT static_link 1 ${layer_archives})
    target_link_libraries(triax_cli PRIVATE -Wl,--as-needed ${static_link})
  endif()
endif()
install(TARGETS triax_cli)
