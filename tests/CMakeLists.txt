# Every test of conelab, registered with CTest.
#   unit/        gtest, one target per module, mirroring the module folders
#   cli/         the `conelab` command line as a user runs it (JSON contract, bad input)
#   integration/ real libraries end to end (DDS on loopback, SQLite files, gRPC on 127.0.0.1)
include(GoogleTest)

set(CONELAB_CYCLONE_LOOPBACK ${PROJECT_SOURCE_DIR}/deploy/cyclonedds-loopback.xml)

function(conelab_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main conelab::warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30
    PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${CONELAB_CYCLONE_LOOPBACK}")
endfunction()

conelab_unit_test(core_math_test unit/core/math/rotation_test.cc unit/core/math/jet_test.cc
  unit/core/math/random_test.cc)
target_link_libraries(core_math_test PRIVATE conelab::core)

conelab_unit_test(core_motion_test unit/core/motion/motion_test.cc unit/core/motion/pivot_test.cc
  unit/core/motion/spline_test.cc)
target_link_libraries(core_motion_test PRIVATE conelab::core)

conelab_unit_test(core_kinematics_test
  unit/core/kinematics/stewart_kinematics_test.cc
  unit/core/kinematics/envelope_test.cc)
target_link_libraries(core_kinematics_test PRIVATE conelab::core)

conelab_unit_test(core_servo_test unit/core/servo/servo_axis_test.cc)
target_link_libraries(core_servo_test PRIVATE conelab::core)

conelab_unit_test(core_analysis_test unit/core/analysis/sine_fit_test.cc
                  unit/core/analysis/multisine_fit_test.cc
                  unit/core/analysis/frequency_response_test.cc)
target_link_libraries(core_analysis_test PRIVATE conelab::core)

conelab_unit_test(core_sensor_test unit/core/sensor/imu_model_test.cc unit/core/sensor/filters_test.cc
  unit/core/sensor/inclinometer_model_test.cc
  unit/core/fusion/tilt_filter_test.cc
  unit/core/sensor/characterisation_test.cc)
target_link_libraries(core_sensor_test PRIVATE conelab::core)

conelab_unit_test(rig_test unit/rig/simulated_rig_test.cc unit/rig/point_runner_test.cc
  unit/rig/campaign_runner_test.cc
  unit/rig/watchdog_test.cc unit/rig/stop_safety_test.cc unit/rig/uncertainty_test.cc
  unit/rig/mechanism_test.cc)
target_link_libraries(rig_test PRIVATE conelab::rig)
# The hardware drivers against their emulators (loopback TCP).
conelab_unit_test(hardware_test unit/rig/hardware/gcs_test.cc unit/rig/hardware/pi_hexapod_test.cc
  unit/rig/hardware/bwvg_test.cc unit/rig/hardware/serial_port_test.cc
  unit/rig/hardware/bwvg_inclinometer_test.cc unit/rig/hardware/inclinometer_emulator_test.cc
  unit/rig/hardware/ascii_lines_test.cc unit/rig/hardware/ascii_inclinometer_test.cc)
target_link_libraries(hardware_test PRIVATE conelab::emulators)

conelab_unit_test(storage_test unit/storage/fault_vfs_test.cc unit/storage/trace_codec_test.cc
  unit/storage/campaign_store_test.cc unit/storage/power_loss_vfs.cc unit/storage/power_loss_test.cc)
target_link_libraries(storage_test PRIVATE conelab::storage)

# SQLite's allocator replaced for the whole binary: its own target.
conelab_unit_test(storage_nomem_test unit/storage/malloc_failure_test.cc)
target_link_libraries(storage_nomem_test PRIVATE conelab::storage)

conelab_unit_test(server_test unit/server/auth_test.cc unit/server/event_queue_test.cc
  unit/server/config_test.cc)
target_link_libraries(server_test PRIVATE conelab::server)

conelab_unit_test(lab_test unit/lab/lab_config_test.cc)
target_link_libraries(lab_test PRIVATE conelab::lab)
target_compile_definitions(lab_test PRIVATE CONELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

conelab_unit_test(paper_test paper/paper_reproduction_test.cc)
target_link_libraries(paper_test PRIVATE conelab::plan)
target_compile_definitions(paper_test PRIVATE CONELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

conelab_unit_test(convert_test unit/proto/geometry_convert_test.cc
  unit/rig/plan_test.cc unit/proto/results_convert_test.cc)
target_link_libraries(convert_test PRIVATE conelab::plan)
target_compile_definitions(convert_test PRIVATE
  CONELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

conelab_unit_test(report_test unit/clients/report/report_test.cc)
target_link_libraries(report_test PRIVATE conelab::report)

conelab_unit_test(toolchain_test integration/toolchain_test.cc)
target_link_libraries(toolchain_test PRIVATE conelab::grpc conelab::dds_types SQLite::SQLite3)

# The CLI as a user runs it: a Python unittest suite driving the real binary.
find_program(CONELAB_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME cli_test
  COMMAND ${CONELAB_PYTHON3} -m unittest -v test_cli
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set_tests_properties(cli_test PROPERTIES
  ENVIRONMENT "CONELAB_BIN=$<TARGET_FILE:conelab>;CONELAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 300)

# The real server driven by Python (unittest modules in integration/, or a script): each test
# gets its own DDS domain so that parallel tests never hear each other.
function(conelab_server_test name domain timeout)
  add_test(NAME ${name} COMMAND ${CONELAB_PYTHON3} ${ARGN}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/integration)
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout}
    ENVIRONMENT "CONELAB_BIN=$<TARGET_FILE:conelab>;CONELAB_RIGD=$<TARGET_FILE:conelab-rigd>;CONELAB_LABD=$<TARGET_FILE:conelab-labd>;CONELAB_PYTHONPATH=${PROJECT_BINARY_DIR}/python;CONELAB_DDS_DOMAIN=${domain};CYCLONEDDS_URI=file://${CONELAB_CYCLONE_LOOPBACK}")
endfunction()

# The API end to end: CLI, Python client, DDS subscribers, SQLite, restarts and kill -9.
conelab_server_test(server_integration_test 61 600 -m unittest -v test_server)
# Authentication and authorization over mutual TLS (certificates generated with openssl).
conelab_server_test(server_security_test 62 300 -m unittest -v test_security)
# Failure paths: storage faults, platform faults through the server, the interrupt policy.
conelab_server_test(server_reliability_test 63 600 -m unittest -v test_reliability)
# The hostile cases: crash loops, latches across restarts, stops from the ramp-in, the guard
# never tripped by an accepted campaign, bounds, atomic admission, stalled watchers, DDS history
# and duplicate rig ids, memory over a long run.
conelab_server_test(server_hostile_test 65 600 -m unittest -v test_hostile)
# The lab server over two rig servers: admission, dispatch, results, failover, labd's kill -9.
conelab_server_test(lab_integration_test 66 600 -m unittest -v test_lab)
# The Python client's traces (numpy, the SQLite decoder) and the Bode-plot example.
conelab_server_test(python_client_test 71 300 -m unittest -v test_python_client)
# The CLI's human output against a server: ids by prefix, times, units, no negative zeros.
conelab_server_test(cli_output_test 73 300 -m unittest -v test_cli_output)
# The servers as services: systemd readiness, the log, --log-level.
conelab_server_test(server_service_test 72 300 -m unittest -v test_service)
# The rig server's dashboard (--http): pages, /api against the gRPC answers, roles.
conelab_server_test(server_http_test 67 300 -m unittest -v test_http)
# A bounded load test: 8 clients for 15 s, a realtime campaign and a slow DDS subscriber
# (tests/load/load_test.py; longer runs by hand, see the README).
conelab_server_test(server_load_test 64 300 ${CMAKE_CURRENT_SOURCE_DIR}/load/load_test.py
  --clients 8 --seconds 15)
set_tests_properties(server_load_test PROPERTIES RUN_SERIAL TRUE)

# The dashboard in a real browser: Debian's chromium (headless) driven by puppeteer-core from
# the npm registry, pinned by tests/browser/package-lock.json and installed into the build tree
# by a fixture (npm ci); screenshots in build/screenshots/.
find_program(CONELAB_NODE node)
find_program(CONELAB_NPM npm)
find_program(CONELAB_CHROMIUM chromium)
if(CONELAB_NODE AND CONELAB_NPM AND CONELAB_CHROMIUM)
  set(browser_dir ${PROJECT_BINARY_DIR}/browser)
  configure_file(browser/package.json ${browser_dir}/package.json COPYONLY)
  configure_file(browser/package-lock.json ${browser_dir}/package-lock.json COPYONLY)
  add_test(NAME browser_npm_ci
    COMMAND ${CONELAB_NPM} ci --no-audit --no-fund --prefix ${browser_dir}
    WORKING_DIRECTORY ${browser_dir})
  set_tests_properties(browser_npm_ci PROPERTIES FIXTURES_SETUP browser TIMEOUT 300)
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/screenshots)
  # Calibration reports: HTML, and PDF printed by the same chromium, read back with poppler.
  find_program(CONELAB_PDFTOPPM pdftoppm)
  if(CONELAB_PDFTOPPM)
    conelab_server_test(server_report_test 69 600 -m unittest -v test_report)
    set_property(TEST server_report_test APPEND PROPERTY ENVIRONMENT
      "CONELAB_SCREENSHOTS=${PROJECT_BINARY_DIR}/screenshots;CONELAB_CHROMIUM=${CONELAB_CHROMIUM}")
  else()
    message(WARNING "poppler-utils missing: the calibration report test is left out (deploy/setup.sh installs it)")
  endif()
  add_test(NAME dashboard_browser_test
    COMMAND ${CONELAB_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/dashboard_test.js)
  set_tests_properties(dashboard_browser_test PROPERTIES FIXTURES_REQUIRED browser TIMEOUT 300
    ENVIRONMENT "CONELAB_BIN=$<TARGET_FILE:conelab>;CONELAB_RIGD=$<TARGET_FILE:conelab-rigd>;CONELAB_LABD=$<TARGET_FILE:conelab-labd>;CONELAB_DDS_DOMAIN=68;CONELAB_NODE_MODULES=${browser_dir}/node_modules;CONELAB_SCREENSHOTS=${PROJECT_BINARY_DIR}/screenshots;CONELAB_CHROMIUM=${CONELAB_CHROMIUM};CYCLONEDDS_URI=file://${CONELAB_CYCLONE_LOOPBACK}")
else()
  message(WARNING "node, npm or chromium missing: the dashboard's browser test is left out (deploy/setup.sh installs them)")
endif()

# The Debian packages: cpack -G DEB, then installed into a scratch root (an overlay over /, in a
# mount namespace of its own) and run from /usr/bin; removed and purged (tests/install/).
add_test(NAME install_test
  COMMAND sh -c "\"${CMAKE_CPACK_COMMAND}\" -G DEB --config CPackConfig.cmake >cpack.log && \"${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh\" packages 70"
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(install_test PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# ROS 2 naming (dds.ros2_names) read by a DDS of another vendor: an eProsima Fast DDS subscriber
# (tests/interop/fastdds_peer.cc) built from the generated conelab_msgs.idl with fastddsgen,
# subscribing by ROS 2's topic and type names (Debian's libfastrtps-dev and fastddsgen).
find_program(CONELAB_FASTDDSGEN fastddsgen)
find_package(fastcdr QUIET)
find_package(fastrtps QUIET)
if(CONELAB_FASTDDSGEN AND fastcdr_FOUND AND fastrtps_FOUND)
  set(_fastdds_gen ${CMAKE_CURRENT_BINARY_DIR}/fastdds_gen)
  set(_fastdds_files ${_fastdds_gen}/conelab_msgs.cxx ${_fastdds_gen}/conelab_msgsPubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${_fastdds_files} ${_fastdds_gen}/conelab_msgs.h ${_fastdds_gen}/conelab_msgsPubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_fastdds_gen}
    COMMAND ${CONELAB_FASTDDSGEN} -replace -d ${_fastdds_gen} ${PROJECT_BINARY_DIR}/proto/conelab_msgs.idl
    DEPENDS ${PROJECT_BINARY_DIR}/proto/conelab_msgs.idl
    COMMENT "Generating the Fast DDS types of conelab_msgs.idl"
    VERBATIM)
  add_executable(fastdds_peer interop/fastdds_peer.cc ${_fastdds_files})
  target_include_directories(fastdds_peer SYSTEM PRIVATE ${_fastdds_gen})
  target_link_libraries(fastdds_peer PRIVATE fastrtps fastcdr)
  conelab_server_test(ros2_names_test 74 300 -m unittest -v test_ros2_names)
  set_property(TEST ros2_names_test APPEND PROPERTY ENVIRONMENT
    "CONELAB_FASTDDS_PEER=$<TARGET_FILE:fastdds_peer>"
    "FASTRTPS_DEFAULT_PROFILES_FILE=${CMAKE_CURRENT_SOURCE_DIR}/interop/fastdds-loopback.xml"
    "CONELAB_ROS2_MSG_DIR=${CONELAB_ROS2_MSG_DIR}")
else()
  message(WARNING "fastddsgen or Fast DDS (libfastrtps-dev) missing: the ROS 2 naming test is left out (deploy/setup.sh installs them)")
endif()
