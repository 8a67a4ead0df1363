# Warnings for conelab's own code only: link conelab::warnings PRIVATE into our targets,
# never into generated code (protobuf, gRPC and idlc output are not warning-clean).
add_library(conelab_warnings INTERFACE)
add_library(conelab::warnings ALIAS conelab_warnings)
target_compile_options(conelab_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
    -Wnon-virtual-dtor -Woverloaded-virtual -Wold-style-cast -Wdouble-promotion>)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string concatenation at -O3
# (GCC bug 105329); they are not in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(conelab_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Wno-restrict>)
endif()
if(CONELAB_WERROR)
  target_compile_options(conelab_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()
