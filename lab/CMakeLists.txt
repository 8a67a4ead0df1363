# conelab-labd: the lab server over many conelab-rigd (lab queue, physics-aware admission,
# dispatch, failover, the lab's results).
# The lab server's configuration (defaults, ranges): for the server and the config fuzzer. No gRPC.
add_library(conelab_lab_config STATIC lab_config.cc)
add_library(conelab::lab_config ALIAS conelab_lab_config)
target_link_libraries(conelab_lab_config PUBLIC conelab::server_config PRIVATE conelab::warnings)

add_library(conelab_lab STATIC lab.cc lab_service.cc lab_store.cc heartbeats.cc)
add_library(conelab::lab ALIAS conelab_lab)
target_link_libraries(conelab_lab PUBLIC conelab::lab_config conelab::server conelab::client
  conelab::plan conelab::storage conelab::grpc conelab::dds PRIVATE conelab::warnings)

add_executable(conelab-labd labd_main.cc)
target_link_libraries(conelab-labd PRIVATE conelab_lab conelab::http conelab::warnings)
target_compile_definitions(conelab-labd PRIVATE CONELAB_VERSION="${PROJECT_VERSION}")
