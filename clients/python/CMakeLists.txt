# The Python client: stubs generated with Debian's protoc and grpc_python_plugin into
# <build>/python/conelab/v1, next to a copy of the conelab_client package, so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c 'import conelab_client'
# works from the build tree.
set(_py ${PROJECT_BINARY_DIR}/python)
set(_outputs)
foreach(_proto ${CONELAB_PROTO_FILES})
  get_filename_component(_name ${_proto} NAME_WE)
  list(APPEND _outputs ${_py}/conelab/v1/${_name}_pb2.py ${_py}/conelab/v1/${_name}_pb2_grpc.py)
endforeach()
add_custom_command(
  OUTPUT ${_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_py}
  COMMAND protobuf::protoc -I ${PROJECT_SOURCE_DIR}/proto --python_out=${_py} --pyi_out=${_py}
          --grpc_out=${_py} --plugin=protoc-gen-grpc=/usr/bin/grpc_python_plugin ${CONELAB_PROTO_FILES}
  DEPENDS ${CONELAB_PROTO_FILES}
  COMMENT "Generating the Python stubs")
file(GLOB _client_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/conelab_client/*.py)
set(_copies)
foreach(_src ${_client_sources})
  get_filename_component(_file ${_src} NAME)
  add_custom_command(OUTPUT ${_py}/conelab_client/${_file}
    COMMAND ${CMAKE_COMMAND} -E copy ${_src} ${_py}/conelab_client/${_file}
    DEPENDS ${_src})
  list(APPEND _copies ${_py}/conelab_client/${_file})
endforeach()
add_custom_target(conelab_python ALL DEPENDS ${_outputs} ${_copies})
