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
