# conelab::hardware — drivers of real instruments behind the rig interfaces (rig/interfaces.h,
# rig/rig.h): a PI hexapod controller over TCP in GCS 2.0 (gcs.h, pi_hexapod.h), the BW-VG
# inclinometers' binary protocol (bwvg.h). POSIX I/O, no
# gRPC. docs/hardware.md.
add_library(conelab_hardware STATIC gcs.cc tcp_link.cc pi_hexapod.cc bwvg.cc serial_port.cc serial_inclinometer.cc bwvg_inclinometer.cc
  ascii_lines.cc ascii_inclinometer.cc)
add_library(conelab::hardware ALIAS conelab_hardware)
target_link_libraries(conelab_hardware PUBLIC conelab::rig PRIVATE conelab::warnings)

# The instruments' emulators, backed by the digital twin: conelab-emu-hexapod,
# conelab-emu-inclinometer.
add_library(conelab_emulators STATIC emu/hexapod_emulator.cc emu/gcs_server.cc emu/inclinometer_emulator.cc
  emu/emulator_support.cc)
add_library(conelab::emulators ALIAS conelab_emulators)
target_link_libraries(conelab_emulators PUBLIC conelab::hardware conelab::rig Threads::Threads
  PRIVATE conelab::warnings)
add_executable(conelab-emu-hexapod emu/emu_hexapod_main.cc)
target_compile_definitions(conelab-emu-hexapod PRIVATE CONELAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(conelab-emu-hexapod PRIVATE conelab_emulators conelab::warnings)
add_executable(conelab-emu-inclinometer emu/emu_inclinometer_main.cc)
target_compile_definitions(conelab-emu-inclinometer PRIVATE CONELAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(conelab-emu-inclinometer PRIVATE conelab_emulators conelab::warnings)
