# conelab-rigd: the rig server (gRPC service, scheduler, DDS publisher) over rig/ and storage/.
add_library(conelab_server STATIC dds_publisher.cc scheduler.cc rig_service.cc)
add_library(conelab::server ALIAS conelab_server)
target_link_libraries(conelab_server PUBLIC conelab::rig conelab::storage conelab::convert
  conelab::dds conelab::proto gRPC::grpc++ PRIVATE conelab::warnings)

add_executable(conelab-rigd main.cc)
target_compile_definitions(conelab-rigd PRIVATE CONELAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(conelab-rigd PRIVATE conelab_server gRPC::grpc++_reflection
  conelab::warnings)
