# Installation and the Debian packages (CPack DEB).
#
#   cmake --install build [--prefix P]      programs in P/bin (default /usr/local), the Python
#                                           package in P/lib/python3/dist-packages, the systemd
#                                           units in P/lib/systemd/system, examples and Cyclone
#                                           XMLs in P/share/conelab, configs in /etc/conelab
#   cd build && cpack -G DEB                conelab-common, conelab-rigd, conelab-labd, conelab,
#                                           python3-conelab (prefix /usr) in build/packages/
#
# Components are the packages. /etc/conelab holds the configs (Debian conffiles: an edited one
# survives an upgrade); DESTDIR stages an install anywhere.
include(GNUInstallDirs)

set(CONELAB_PY_DIR lib/python3/dist-packages)
set(CONELAB_SHARE_DIR ${CMAKE_INSTALL_DATADIR}/conelab)

# --- programs ---
install(TARGETS conelab-rigd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rigd)
install(TARGETS conelab-labd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT labd)
install(TARGETS conelab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cli)

# --- systemd units: ExecStart names the programs where this install puts them ---
foreach(unit conelab-rigd conelab-labd)
  string(REPLACE "conelab-" "" component ${unit})
  install(CODE "
    set(CONELAB_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
    set(unit_dir \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\")
    file(MAKE_DIRECTORY \"\${unit_dir}\")
    configure_file(\"${PROJECT_SOURCE_DIR}/deploy/${unit}.service.in\" \"\${unit_dir}/${unit}.service\" @ONLY)
    message(STATUS \"Installing: \${unit_dir}/${unit}.service\")"
    COMPONENT ${component})
endforeach()

# --- configs (conffiles) and shared files ---
install(FILES deploy/rigd.example.json DESTINATION /etc/conelab RENAME rigd.json
        PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ COMPONENT rigd)
install(FILES deploy/labd.example.json DESTINATION /etc/conelab RENAME labd.json
        PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ COMPONENT labd)
install(FILES deploy/cyclonedds-lan.xml DESTINATION /etc/conelab COMPONENT common)
install(FILES deploy/cyclonedds-loopback.xml deploy/cyclonedds-lan.xml deploy/rigd.example.json
              deploy/labd.example.json deploy/geometry-default.json deploy/geometry-compact.json
        DESTINATION ${CONELAB_SHARE_DIR} COMPONENT common)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/conelab-common COMPONENT common)
# The ROS 2 message package of the streams (dds.ros2_names): its package files and the .msg
# files generated from the IDL, for a ROS 2 workspace.
install(FILES deploy/ros2/conelab_msgs/package.xml deploy/ros2/conelab_msgs/CMakeLists.txt
        DESTINATION ${CONELAB_SHARE_DIR}/ros2/conelab_msgs COMPONENT common)
install(DIRECTORY ${CONELAB_ROS2_MSG_DIR}/ DESTINATION ${CONELAB_SHARE_DIR}/ros2/conelab_msgs/msg
        COMPONENT common FILES_MATCHING PATTERN "*.msg")

# --- the Python client: the package and the stubs generated from the .proto files ---
install(DIRECTORY clients/python/conelab_client DESTINATION ${CONELAB_PY_DIR} COMPONENT python
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY ${PROJECT_BINARY_DIR}/python/conelab DESTINATION ${CONELAB_PY_DIR} COMPONENT python
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY clients/python/examples/ DESTINATION ${CONELAB_SHARE_DIR}/examples/python
        COMPONENT python FILES_MATCHING PATTERN "*.py")

# --- CPack: one .deb per component ---
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME conelab)
set(CPACK_PACKAGE_VENDOR "conelab")
set(CPACK_PACKAGE_CONTACT "conelab maintainers <conelab@localhost>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "dynamic tilt testing of MEMS inclinometers on a Stewart platform")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_OUTPUT_FILE_PREFIX ${PROJECT_BINARY_DIR}/packages)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL common rigd labd cli python)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)          # Depends from the ELF files (dpkg-shlibdeps)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS OFF)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)

set(_scripts ${PROJECT_SOURCE_DIR}/deploy/debian)
set(CPACK_DEBIAN_COMMON_PACKAGE_NAME conelab-common)
set(CPACK_DEBIAN_COMMON_PACKAGE_ARCHITECTURE all)
set(CPACK_DEBIAN_COMMON_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_COMMON_DESCRIPTION "conelab: the system user, state directory and shared files\n The conelab system user and /var/lib/conelab, where the rig and lab servers keep their\n SQLite files; the Cyclone DDS configurations (loopback and LAN) and example configs.")
set(CPACK_DEBIAN_COMMON_PACKAGE_CONTROL_EXTRA "${_scripts}/common/conffiles;${_scripts}/common/postinst;${_scripts}/common/postrm")
set(CPACK_DEBIAN_COMMON_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_RIGD_PACKAGE_NAME conelab-rigd)
set(CPACK_DEBIAN_RIGD_PACKAGE_DEPENDS "conelab-common (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_RIGD_DESCRIPTION "conelab rig server: gRPC campaigns, live DDS streams, SQLite results\n Schedules conical test campaigns on a Stewart platform (the digital twin or a real rig),\n streams pose and tilt over Cyclone DDS and keeps results in SQLite. systemd unit\n conelab-rigd (Type=notify), configured in /etc/conelab/rigd.json.")
set(CPACK_DEBIAN_RIGD_PACKAGE_CONTROL_EXTRA "${_scripts}/rigd/conffiles;${_scripts}/rigd/postinst;${_scripts}/rigd/prerm;${_scripts}/rigd/postrm")
set(CPACK_DEBIAN_RIGD_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_LABD_PACKAGE_NAME conelab-labd)
set(CPACK_DEBIAN_LABD_PACKAGE_DEPENDS "conelab-common (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_LABD_DESCRIPTION "conelab lab server: one queue over many conelab rig servers\n Admission by each rig's physics, dispatch, failover and the lab's results in SQLite.\n systemd unit conelab-labd (Type=notify), configured in /etc/conelab/labd.json.")
set(CPACK_DEBIAN_LABD_PACKAGE_CONTROL_EXTRA "${_scripts}/labd/conffiles;${_scripts}/labd/postinst;${_scripts}/labd/prerm;${_scripts}/labd/postrm")
set(CPACK_DEBIAN_LABD_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_CLI_PACKAGE_NAME conelab)
set(CPACK_DEBIAN_CLI_PACKAGE_RECOMMENDS "chromium")   # PDF calibration reports
set(CPACK_DEBIAN_CLI_DESCRIPTION "conelab command line: kinematics, simulation, campaigns, reports\n The conelab CLI: platform kinematics and the digital twin offline; campaigns, traces,\n streams and calibration reports against rig and lab servers.")

set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-conelab)
set(CPACK_DEBIAN_PYTHON_PACKAGE_ARCHITECTURE all)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS "python3, python3-grpcio, python3-protobuf")
set(CPACK_DEBIAN_PYTHON_PACKAGE_SUGGESTS "python3-numpy, python3-matplotlib")
set(CPACK_DEBIAN_PYTHON_PACKAGE_CONTROL_EXTRA "${_scripts}/python/prerm")
set(CPACK_DEBIAN_PYTHON_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PYTHON_DESCRIPTION "conelab Python client (gRPC) for rig and lab servers\n RigClient and LabClient: submit campaigns, watch them, read results and traces (also as\n numpy arrays), and decode trace chunks from a rig's SQLite file.")

include(CPack)
