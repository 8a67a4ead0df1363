# clients/cpp: the C++ client library of the rig server and the `conelab` command-line client.
add_library(conelab_client STATIC client/rig_client.cc client/lab_client.cc)
add_library(conelab::client ALIAS conelab_client)
target_link_libraries(conelab_client PUBLIC conelab::grpc conelab::core PRIVATE conelab::warnings)

# Calibration reports: HTML with SVG plots, printed to PDF by headless Chromium (no gRPC here).
add_library(conelab_report STATIC report/svg_plot.cc report/calibration_report.cc)
add_library(conelab::report ALIAS conelab_report)
target_link_libraries(conelab_report PUBLIC conelab::proto conelab::core PRIVATE conelab::warnings)
target_compile_definitions(conelab_report PRIVATE CONELAB_VERSION="${PROJECT_VERSION}")

add_library(conelab_cli_lib STATIC
  cli/report_command.cc
  cli/results_json.cc
  cli/server_commands.cc
  cli/args.cc
  cli/json_output.cc
  cli/text_table.cc
  cli/common_options.cc
  cli/motion_commands.cc
  cli/kinematics_commands.cc
  cli/simulate_commands.cc
  cli/sweep_commands.cc
  cli/identify_command.cc
)
target_link_libraries(conelab_cli_lib PUBLIC nlohmann_json::nlohmann_json conelab::core conelab::rig conelab::plan conelab::convert conelab::client conelab::dds
  conelab::auth conelab::report
  PRIVATE conelab::warnings)

add_executable(conelab cli/main.cc)
target_link_libraries(conelab PRIVATE conelab_cli_lib conelab::warnings)
target_compile_definitions(conelab PRIVATE CONELAB_VERSION="${PROJECT_VERSION}")
