# conelab-rigd: the rig server (gRPC service, scheduler, DDS publisher) over rig/ and storage/.
find_package(OpenSSL REQUIRED)

# Bearer tokens (generation, SHA-256, roles), their check on a call, the config's validation:
# shared by the server, the CLI's `token` command and the config fuzzer.
add_library(conelab_token STATIC token.cc auth.cc config.cc)
add_library(conelab::token ALIAS conelab_token)
target_link_libraries(conelab_token PUBLIC conelab::proto conelab::core gRPC::grpc++
  PRIVATE OpenSSL::Crypto conelab::warnings)

add_library(conelab_server STATIC dds_publisher.cc scheduler.cc rig_service.cc crash_journal.cc
  campaign_events.cc realtime_pacer.cc run_recorder.cc test_hooks.cc)
add_library(conelab::server ALIAS conelab_server)
target_link_libraries(conelab_server PUBLIC conelab::rig conelab::storage conelab::convert
  conelab::dds conelab::proto conelab::token gRPC::grpc++ PRIVATE conelab::warnings)

add_executable(conelab-rigd main.cc)
target_compile_definitions(conelab-rigd PRIVATE CONELAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(conelab-rigd PRIVATE conelab_server gRPC::grpc++_reflection
  conelab::warnings)
