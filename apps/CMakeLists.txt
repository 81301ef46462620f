add_executable(triax_cli
  triax/main.cpp
  triax/cli_common.cpp
  triax/cmd_static.cpp
  triax/cmd_calibrate.cpp
  triax/cmd_calibrate_imu.cpp
  triax/mag_flags.cpp
  triax/cmd_apply.cpp
  triax/cmd_evaluate.cpp
  triax/cmd_compare.cpp
  triax/cmd_simulate.cpp
  triax/cmd_demo.cpp
  triax/cmd_allan.cpp
)
set_target_properties(triax_cli PROPERTIES OUTPUT_NAME triax RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(triax_cli PRIVATE triax::triax CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json triax_warnings)
install(TARGETS triax_cli)
