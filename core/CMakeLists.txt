# conelab::core — pure C++ and Eigen: units and rotations, motions, Stewart kinematics and the
# capability envelope (later: servo, sensors, fusion, analysis). No I/O, no threads, no other
# library: if it is not linked here its headers cannot creep in.
add_library(conelab_core STATIC
  common/status.cc
  math/rotation.cc
  motion/motion.cc
  motion/pivot.cc
  kinematics/stewart_geometry.cc
  kinematics/stewart_kinematics.cc
  kinematics/envelope.cc
)
add_library(conelab::core ALIAS conelab_core)
target_include_directories(conelab_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(conelab_core PUBLIC Eigen3::Eigen PRIVATE conelab::warnings)
target_sources(conelab_core PRIVATE
  servo/servo_axis.cc
  analysis/sine_fit.cc
  analysis/multisine_fit.cc
  analysis/frequency_response.cc
  sensor/imu_model.cc
  sensor/inclinometer_model.cc
  fusion/tilt_filter.cc
)
