# conelab::rig — the rig's hardware interfaces (Platform, Turntable, Inclinometer), the digital
# twin that implements them, and the test-point runner. Builds on core only.
add_library(conelab_rig STATIC
  lifecycle.cc
  twin/simulated_rig.cc
  point_runner.cc
  twin/simulation.cc
  campaign.cc
  rig.cc
  twin/twin_rig.cc
)
add_library(conelab::rig ALIAS conelab_rig)
target_link_libraries(conelab_rig PUBLIC conelab::core PRIVATE conelab::warnings)
target_link_libraries(conelab_rig PUBLIC Threads::Threads)

# conelab::plan — a campaign spec planned against a rig (validation with field paths, presets,
# overrides, automatic angles from the envelope, the submission check of every command): the
# domain code the server's Submit and the CLI's sweep and submit share. Over the wire messages.
add_library(conelab_plan STATIC plan.cc)
add_library(conelab::plan ALIAS conelab_plan)
target_link_libraries(conelab_plan PUBLIC conelab::rig conelab::convert conelab::proto
  PRIVATE conelab::warnings)
add_subdirectory(hardware)
