# Wire contracts, one source of truth each:
#   conelab/v1/*.proto -> conelab::proto   (protobuf messages, one library: no gRPC)
#                      -> conelab::grpc    (the gRPC service stubs, over conelab::proto)
#   dds/*.idl          -> conelab::dds_types (Cyclone DDS C types from idlc, one library)
# and conelab::convert, the one place where wire messages become core and rig types (units
# converted, every field validated with its path and range). Planning is rig/plan (conelab::plan).

set(CONELAB_PROTO_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/conelab/v1/geometry.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/conelab/v1/campaign.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/conelab/v1/config.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/conelab/v1/rig_service.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/conelab/v1/lab_service.proto
)
set(CONELAB_PROTO_FILES ${CONELAB_PROTO_FILES} PARENT_SCOPE)

add_library(conelab_proto STATIC ${CONELAB_PROTO_FILES})
add_library(conelab::proto ALIAS conelab_proto)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${_gen})
protobuf_generate(TARGET conelab_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${_gen})
# SYSTEM: generated headers are not ours to warn about.
target_include_directories(conelab_proto SYSTEM PUBLIC ${_gen})
target_link_libraries(conelab_proto PUBLIC protobuf::libprotobuf)

# The service stubs: rig_service.proto and lab_service.proto declare services.
add_library(conelab_grpc STATIC ${CMAKE_CURRENT_SOURCE_DIR}/conelab/v1/rig_service.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/conelab/v1/lab_service.proto)
add_library(conelab::grpc ALIAS conelab_grpc)
protobuf_generate(TARGET conelab_grpc LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${_gen})
target_link_libraries(conelab_grpc PUBLIC conelab::proto gRPC::grpc++)

# DDS types: idlc emits C99; compile it once here rather than into every consumer.
# The same streams under ROS 2's names (RigConfig.dds.ros2_names): an IDL and .msg files
# generated from conelab_stream.idl (cmake/Ros2Msgs.cmake), compiled beside it.
include(${PROJECT_SOURCE_DIR}/cmake/Ros2Msgs.cmake)
set(CONELAB_ROS2_MSG_DIR ${CMAKE_CURRENT_BINARY_DIR}/ros2/conelab_msgs/msg PARENT_SCOPE)
conelab_ros2_msgs(${CMAKE_CURRENT_SOURCE_DIR}/dds/conelab_stream.idl ${CMAKE_CURRENT_BINARY_DIR}/conelab_msgs.idl
                  ${CMAKE_CURRENT_BINARY_DIR}/ros2/conelab_msgs/msg)
idlc_generate(TARGET conelab_dds_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/dds/conelab_stream.idl)
idlc_generate(TARGET conelab_ros2_idl FILES ${CMAKE_CURRENT_BINARY_DIR}/conelab_msgs.idl)
add_library(conelab_dds_types STATIC ${CMAKE_CURRENT_BINARY_DIR}/conelab_stream.c
  ${CMAKE_CURRENT_BINARY_DIR}/conelab_msgs.c)
add_dependencies(conelab_dds_types conelab_ros2_idl)
add_library(conelab::dds_types ALIAS conelab_dds_types)
add_dependencies(conelab_dds_types conelab_dds_idl)
target_include_directories(conelab_dds_types SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(conelab_dds_types PUBLIC CycloneDDS::ddsc)

# The DDS streams (topics, QoS, RAII entities) for server and clients, with the loopback
# configuration of deploy/ embedded: one source for it.
file(READ ${PROJECT_SOURCE_DIR}/deploy/cyclonedds-loopback.xml CONELAB_LOOPBACK_XML)
string(REGEX REPLACE "<!--.*-->" "" CONELAB_LOOPBACK_XML "${CONELAB_LOOPBACK_XML}")
string(REGEX REPLACE "<\\?xml[^>]*>" "" CONELAB_LOOPBACK_XML "${CONELAB_LOOPBACK_XML}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/dds_loopback_config.h.in
  "// Generated from deploy/cyclonedds-loopback.xml\n#pragma once\nstatic const char kLoopbackConfigXml[] = R\"xml(@CONELAB_LOOPBACK_XML@)xml\";\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/dds_loopback_config.h.in
  ${CMAKE_CURRENT_BINARY_DIR}/dds_loopback_config.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/deploy/cyclonedds-loopback.xml)
add_library(conelab_dds STATIC dds/dds_streams.cc)
add_library(conelab::dds ALIAS conelab_dds)
target_link_libraries(conelab_dds PUBLIC conelab::dds_types conelab::core PRIVATE conelab::warnings)
target_include_directories(conelab_dds PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

add_library(conelab_convert STATIC convert/geometry_convert.cc convert/json_message.cc
  convert/campaign_convert.cc convert/json_locator.cc convert/results_convert.cc)
add_library(conelab::convert ALIAS conelab_convert)
target_link_libraries(conelab_convert PUBLIC conelab::core conelab::rig conelab::proto
  PRIVATE conelab::warnings)
