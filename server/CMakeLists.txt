# conelab-rigd: the rig server (gRPC service, scheduler, DDS publisher) over rig/ and storage/.
# The server's configuration (defaults, ranges, transport): for the server and the config
# fuzzer. No gRPC.
add_library(conelab_server_config STATIC config.cc)
add_library(conelab::server_config ALIAS conelab_server_config)
target_link_libraries(conelab_server_config PUBLIC conelab::proto conelab::auth conelab::core
  PRIVATE conelab::warnings)

# The services' log (spdlog; journald under systemd) and systemd readiness (libsystemd).
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(conelab_service_log STATIC service_log.cc)
add_library(conelab::service_log ALIAS conelab_service_log)
target_link_libraries(conelab_service_log PUBLIC conelab::core spdlog::spdlog gRPC::grpc++
  PRIVATE PkgConfig::SYSTEMD conelab::warnings)

add_library(conelab_server STATIC auth.cc serving.cc dds_publisher.cc scheduler.cc admission.cc execution.cc rig_faults.cc rig_service.cc crash_journal.cc
  campaign_events.cc realtime_pacer.cc run_recorder.cc test_hooks.cc)
add_library(conelab::server ALIAS conelab_server)
target_link_libraries(conelab_server PUBLIC conelab::rig conelab::plan conelab::storage conelab::convert
  conelab::dds conelab::grpc conelab::auth conelab::server_config conelab::service_log gRPC::grpc++
  gRPC::grpc++_reflection PRIVATE conelab::warnings)

add_executable(conelab-rigd main.cc)
target_compile_definitions(conelab-rigd PRIVATE CONELAB_VERSION="${PROJECT_VERSION}")
target_link_libraries(conelab-rigd PRIVATE conelab_server gRPC::grpc++_reflection
  conelab::warnings)

# The dashboard (--http): the pages and /api over the server's in-process gRPC channel. The
# page files of server/web/ (and the pinned plotting library) are embedded at build time.
# Debian's cpp-httplib is a compiled library with its header (pkg-config cpp-httplib).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(CONELAB_WEB_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/web/page.html ${CMAKE_CURRENT_SOURCE_DIR}/web/app.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/style.css ${CMAKE_CURRENT_SOURCE_DIR}/web/vendor/uPlot.iife.min.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/vendor/uPlot.min.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc "-DFILES=${CONELAB_WEB_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_web.cmake
  DEPENDS ${CONELAB_WEB_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_web.cmake
  COMMENT "Embedding the dashboard's pages"
  VERBATIM)
add_library(conelab_http STATIC http_gateway.cc live_feed.cc ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
add_library(conelab::http ALIAS conelab_http)
target_link_libraries(conelab_http PUBLIC conelab::server_config conelab::grpc conelab::dds conelab::core gRPC::grpc++
  PRIVATE PkgConfig::HTTPLIB conelab::storage conelab::warnings)
target_link_libraries(conelab-rigd PRIVATE conelab_http)
