# clients/cpp: the `conelab` command-line client.
add_library(conelab_cli_lib STATIC
  cli/args.cc
  cli/json_value.cc
  cli/common_options.cc
  cli/motion_commands.cc
  cli/kinematics_commands.cc
  cli/simulate_commands.cc
  cli/sweep_commands.cc
)
target_link_libraries(conelab_cli_lib PUBLIC conelab::core conelab::rig conelab::convert
  PRIVATE conelab::warnings)

add_executable(conelab cli/main.cc)
target_link_libraries(conelab PRIVATE conelab_cli_lib conelab::warnings)
