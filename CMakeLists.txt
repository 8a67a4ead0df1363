# conelab — dynamic tilt testing of MEMS inclinometers with conical motions on a
# 6-DOF Stewart platform. One CMake project; each module is a target with an alias
# (conelab::core, ...) and the dependencies point one way:
#   core <- rig <- server;  storage <- server;  proto (generated) <- convert, server, clients.
cmake_minimum_required(VERSION 3.25)
project(conelab VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CONELAB_BUILD_TESTS "Build the test suite" ON)
option(CONELAB_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)
option(CONELAB_WERROR "Treat warnings in conelab's own code as errors" OFF)
set(CONELAB_SANITIZE "" CACHE STRING "Sanitizers for all code, e.g. address,undefined or thread")
option(CONELAB_FUZZ "Build the libFuzzer targets (clang; tests/fuzz, deploy/fuzz.sh)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(CONELAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CONELAB_FUZZ needs clang (CXX=clang++-14)")
  endif()
  # Coverage for libFuzzer and ASan + UBSan in all code; the fuzzer's main() only in the targets.
  # Eigen's internals stay out of the coverage feedback (tests/fuzz/coverage_ignorelist.txt). The
  # copy's name carries the list's hash: neither ninja nor ccache reads a file named in a flag, so a
  # changed list must change the command line to rebuild what it instruments.
  set(conelab_ignorelist ${CMAKE_SOURCE_DIR}/tests/fuzz/coverage_ignorelist.txt)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${conelab_ignorelist})
  file(SHA256 ${conelab_ignorelist} conelab_ignorelist_sha)
  string(SUBSTRING ${conelab_ignorelist_sha} 0 12 conelab_ignorelist_sha)
  set(conelab_ignorelist_copy ${CMAKE_BINARY_DIR}/coverage_ignorelist-${conelab_ignorelist_sha}.txt)
  configure_file(${conelab_ignorelist} ${conelab_ignorelist_copy} COPYONLY)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -fsanitize-coverage-ignorelist=${conelab_ignorelist_copy})
  add_link_options(-fsanitize=address,undefined)
endif()

if(CONELAB_SANITIZE)
  add_compile_options(-fsanitize=${CONELAB_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${CONELAB_SANITIZE})
endif()

# The system libraries, all from Debian's packages (see deploy/setup.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)          # CMake's FindProtobuf: Debian ships no config
find_package(gRPC CONFIG REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)   # the CLI's JSON output
find_package(Threads REQUIRED)

include(cmake/ConelabWarnings.cmake)

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(rig)
add_subdirectory(auth)
add_subdirectory(storage)
add_subdirectory(server)
add_subdirectory(clients/cpp)
add_subdirectory(lab)
add_subdirectory(clients/python)

if(CONELAB_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
elseif(CONELAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CONELAB_BUILD_BENCHMARKS AND NOT CONELAB_FUZZ)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
include(cmake/ConelabInstall.cmake)
