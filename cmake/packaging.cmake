# What `cmake --install build --prefix P` installs, in four components,
# each one Debian package (deploy/package.sh runs CPack's DEB generator):
#   server  objmem-server (sbin), its systemd unit and /etc/default file
#   lab     objmem-lab, the evaluations and descriptions (it links PCL), with
#           the plotting script its --plot runs
#   client  the objmem CLI (no PCL, no SQLite), the C++ client library (static: libobjmem_client
#           and the generated objmem.v1 code, libobjmem_proto) with the
#           headers it exposes, its CMake package (find_package(objmem):
#           objmem::client) and pkg-config file (objmem-client); it needs
#           gRPC, Protobuf and Abseil only, never PCL, SQLite or libpq
#   python  the objmem Python package (client and objmem.v1 stubs)
#   ros     the ROS 1 bridge node, objmem-bridge (roscpp over the C++
#           client), where the build has it (client/ros/CMakeLists.txt)
include(CMakePackageConfigHelpers)

set(OBJMEM_INCLUDE_ROOT ${CMAKE_INSTALL_INCLUDEDIR}/objmem)
set(OBJMEM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/objmem)
# Debian's python3 reads /usr/lib/python3/dist-packages.
set(OBJMEM_PYTHON_DIR lib/python3/dist-packages CACHE STRING
    "Where the objmem Python package is installed, below the prefix")

# The server.
install(TARGETS objmem-server RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR}
  COMPONENT server)
install(FILES deploy/systemd/objmem-server.service
  DESTINATION lib/systemd/system COMPONENT server)
# Configuration goes to /etc for an install into /usr (the packages) and
# to PREFIX/etc otherwise, as GNUInstallDirs decides; decided at install
# time, since the packages are installed with the prefix /usr (into DESTDIR:
# CPACK_SET_DESTDIR) from a build configured for any prefix.
install(CODE [[
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(OBJMEM_SYSCONFDIR ../etc)
  else()
    set(OBJMEM_SYSCONFDIR etc)
  endif()
]] COMPONENT server)
install(FILES deploy/systemd/objmem-server.default
  DESTINATION \${OBJMEM_SYSCONFDIR}/default RENAME objmem-server
  COMPONENT server)

# The CLI, and the lab with the plotting script `objmem-lab evaluate --plot`
# runs.
install(TARGETS objmem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  COMPONENT client)
install(TARGETS objmem-lab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  COMPONENT lab)
install(FILES client/python/plot_results.py
  DESTINATION ${CMAKE_INSTALL_DATADIR}/objmem COMPONENT lab)

# The C++ client library and its CMake package.
set_target_properties(objmem_client PROPERTIES EXPORT_NAME client)
set_target_properties(objmem_proto PROPERTIES EXPORT_NAME proto)
set_target_properties(objmem_cloud PROPERTIES EXPORT_NAME cloud)
foreach(target objmem_client objmem_proto objmem_cloud)
  target_include_directories(${target}
    INTERFACE $<INSTALL_INTERFACE:${OBJMEM_INCLUDE_ROOT}>)
endforeach()
install(TARGETS objmem_client objmem_proto objmem_cloud EXPORT objmemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT client)
install(FILES client/memory_client.h
  DESTINATION ${OBJMEM_INCLUDE_ROOT}/client COMPONENT client)
install(FILES cloud/point_cloud.h cloud/scene_cloud.h
  DESTINATION ${OBJMEM_INCLUDE_ROOT}/cloud COMPONENT client)
install(FILES
  ${PROJECT_BINARY_DIR}/proto/objmem/v1/perceptual_memory.pb.h
  ${PROJECT_BINARY_DIR}/proto/objmem/v1/perceptual_memory.grpc.pb.h
  DESTINATION ${OBJMEM_INCLUDE_ROOT}/objmem/v1 COMPONENT client)
install(EXPORT objmemTargets NAMESPACE objmem::
  DESTINATION ${OBJMEM_CMAKE_DIR} COMPONENT client)
configure_package_config_file(cmake/objmemConfig.cmake.in
  ${PROJECT_BINARY_DIR}/objmemConfig.cmake
  INSTALL_DESTINATION ${OBJMEM_CMAKE_DIR})
# 0.x: a new minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/objmemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/objmemConfig.cmake
  ${PROJECT_BINARY_DIR}/objmemConfigVersion.cmake
  DESTINATION ${OBJMEM_CMAKE_DIR} COMPONENT client)
# pkg-config: the prefix is found from the file's own place, so the file
# holds wherever the tree is installed (--prefix at install time).
file(RELATIVE_PATH OBJMEM_PC_TO_PREFIX
  /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/objmem-client.pc.in ${PROJECT_BINARY_DIR}/objmem-client.pc
  @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/objmem-client.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT client)

# The Python package, as the build holds it (client/CMakeLists.txt,
# proto/CMakeLists.txt).
install(DIRECTORY ${PROJECT_BINARY_DIR}/python/objmem
  DESTINATION ${OBJMEM_PYTHON_DIR} COMPONENT python
  FILES_MATCHING PATTERN "*.py")
# The ROS bridge node.
set(OBJMEM_PACKAGES server:objmem-server client:objmem-client lab:objmem-lab
  python:python3-objmem)
if(TARGET objmem-bridge)
  install(TARGETS objmem-bridge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    COMPONENT ros)
  # The ROS package `objmem` where Debian's ROS looks (rospkg searches
  # share/), so that `roslaunch objmem objmem_bridge.launch` runs the
  # installed node: its package.xml and launch file, and the node where
  # roslaunch finds a package's executables (lib/objmem, catkin's libexec).
  install(FILES client/ros/package.xml client/ros/objmem_bridge.launch
    DESTINATION ${CMAKE_INSTALL_DATADIR}/objmem COMPONENT ros)
  install(CODE [[
    file(MAKE_DIRECTORY "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/lib/objmem")
    file(CREATE_LINK ../../bin/objmem-bridge
      "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/lib/objmem/objmem-bridge" SYMBOLIC)
  ]] COMPONENT ros)
  list(APPEND OBJMEM_PACKAGES ros:objmem-ros)
endif()

# Manual pages: objmem-server(8), objmem(1) and objmem-lab(1) from the
# programs' own --help
# (help2man; deploy/package.sh requires it), objmem-bridge(1) written
# (client/ros/objmem-bridge.1: its --help needs a ROS master).
find_program(OBJMEM_HELP2MAN help2man)
if(OBJMEM_HELP2MAN)
  set(man ${PROJECT_BINARY_DIR}/man)
  add_custom_command(
    OUTPUT ${man}/objmem-server.8.gz ${man}/objmem.1.gz
      ${man}/objmem-lab.1.gz ${man}/objmem-bridge.1.gz
    COMMAND ${CMAKE_COMMAND} -E make_directory ${man}
    COMMAND ${OBJMEM_HELP2MAN} --no-info --section 8
      --name "networked perceptual memory for open-ended 3D object recognition"
      --output ${man}/objmem-server.8 $<TARGET_FILE:objmem-server>
    COMMAND ${OBJMEM_HELP2MAN} --no-info --section 1
      --name "client and load generator of objmem-server"
      --output ${man}/objmem.1 $<TARGET_FILE:objmem>
    COMMAND ${OBJMEM_HELP2MAN} --no-info --section 1
      --name "the evaluations and descriptions of objmem"
      --output ${man}/objmem-lab.1 $<TARGET_FILE:objmem-lab>
    COMMAND ${CMAKE_COMMAND} -E copy
      ${PROJECT_SOURCE_DIR}/client/ros/objmem-bridge.1 ${man}/objmem-bridge.1
    COMMAND gzip -9nf ${man}/objmem-server.8 ${man}/objmem.1
      ${man}/objmem-lab.1 ${man}/objmem-bridge.1
    DEPENDS objmem-server objmem objmem-lab
      ${PROJECT_SOURCE_DIR}/client/ros/objmem-bridge.1
    COMMENT "Generating the manual pages")
  add_custom_target(objmem_man ALL DEPENDS ${man}/objmem-server.8.gz
    ${man}/objmem.1.gz ${man}/objmem-lab.1.gz ${man}/objmem-bridge.1.gz)
  install(FILES ${man}/objmem-server.8.gz
    DESTINATION ${CMAKE_INSTALL_MANDIR}/man8 COMPONENT server)
  install(FILES ${man}/objmem.1.gz
    DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT client)
  install(FILES ${man}/objmem-lab.1.gz
    DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT lab)
  if(TARGET objmem-bridge)
    install(FILES ${man}/objmem-bridge.1.gz
      DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT ros)
  endif()
endif()

# Each package's copyright and changelog, where Debian keeps them.
foreach(package IN LISTS OBJMEM_PACKAGES)
  string(REPLACE ":" ";" pair ${package})
  list(GET pair 0 component)
  list(GET pair 1 name)
  install(FILES deploy/debian/copyright
    DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${name} COMPONENT ${component})
  install(FILES ${PROJECT_BINARY_DIR}/debian/changelog.Debian.gz
    DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${name} COMPONENT ${component})
endforeach()
configure_file(deploy/debian/changelog.in
  ${PROJECT_BINARY_DIR}/debian/changelog.Debian @ONLY)
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/debian/changelog.Debian.gz
  COMMAND gzip -9nkf ${PROJECT_BINARY_DIR}/debian/changelog.Debian
  DEPENDS ${PROJECT_BINARY_DIR}/debian/changelog.Debian)
add_custom_target(objmem_changelog ALL
  DEPENDS ${PROJECT_BINARY_DIR}/debian/changelog.Debian.gz)

# The Debian packages (CPack's DEB generator: the packages come from the
# install rules above, with no second description of what goes where).
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL)
foreach(package IN LISTS OBJMEM_PACKAGES)
  string(REGEX REPLACE ":.*" "" component ${package})
  list(APPEND CPACK_COMPONENTS_ALL ${component})
endforeach()
set(CPACK_PACKAGE_NAME objmem)
set(CPACK_PACKAGE_VENDOR objmem)
set(CPACK_PACKAGE_CONTACT "objmem maintainers <objmem@example.org>")
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE https://example.org/objmem)
# Depends of the binaries from their libraries (dpkg-shlibdeps).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_SERVER_PACKAGE_NAME objmem-server)
set(CPACK_DEBIAN_SERVER_PACKAGE_SECTION net)
set(CPACK_COMPONENT_SERVER_DESCRIPTION
  "networked perceptual memory for open-ended 3D object recognition
objmem-server describes each object point cloud a robot sends with the
GOOD shape descriptor and colour, answers with the nearest known
category, and learns new categories from a few views at any time. It
runs as the systemd service objmem-server.service, its memory in
/var/lib/objmem and its flags in /etc/default/objmem-server.")
set(CPACK_DEBIAN_SERVER_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/deploy/debian/server/conffiles
  ${PROJECT_SOURCE_DIR}/deploy/debian/server/postinst
  ${PROJECT_SOURCE_DIR}/deploy/debian/server/prerm
  ${PROJECT_SOURCE_DIR}/deploy/debian/server/postrm)

set(CPACK_DEBIAN_CLIENT_PACKAGE_NAME objmem-client)
set(CPACK_DEBIAN_CLIENT_PACKAGE_SECTION net)
# What a program built against the library needs; the CLI's own Depends
# come from its libraries.
set(CPACK_DEBIAN_CLIENT_PACKAGE_RECOMMENDS
  "libgrpc++-dev, libprotobuf-dev, libabsl-dev, protobuf-compiler-grpc")
set(CPACK_COMPONENT_CLIENT_DESCRIPTION
  "client of objmem-server: CLI and C++ client library
objmem teaches, recognizes (single views and whole scenes), corrects,
imports, administers and load-tests objmem-server. It and the C++ client
library (find_package(objmem): objmem::client; pkg-config objmem-client)
link gRPC and Protobuf only, never PCL or SQLite: light on a robot.")

set(CPACK_DEBIAN_LAB_PACKAGE_NAME objmem-lab)
set(CPACK_DEBIAN_LAB_PACKAGE_SECTION science)
# The plots of --plot.
set(CPACK_DEBIAN_LAB_PACKAGE_SUGGESTS "python3-matplotlib")
set(CPACK_COMPONENT_LAB_DESCRIPTION
  "evaluations and descriptions of objmem
objmem-lab runs the paper's evaluations of GOOD with colour (offline
10-fold cross-validation, the open-ended simulated teacher, lighting and
scenes) in the process or against objmem-server, and describes point
cloud files locally. It links PCL.")

set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-objmem)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
set(CPACK_DEBIAN_PYTHON_PACKAGE_ARCHITECTURE all)
# Pure Python: nothing for dpkg-shlibdeps to read.
set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS
  "python3:any, python3-grpcio, python3-protobuf")
set(CPACK_DEBIAN_PYTHON_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/deploy/debian/python/postinst
  ${PROJECT_SOURCE_DIR}/deploy/debian/python/prerm)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SUGGESTS "python3-numpy")
set(CPACK_COMPONENT_PYTHON_DESCRIPTION
  "Python client of objmem-server
import objmem: teach, recognize and correct against objmem-server, with
the objmem.v1 messages and stubs.")

set(CPACK_DEBIAN_ROS_PACKAGE_NAME objmem-ros)
set(CPACK_DEBIAN_ROS_PACKAGE_SECTION science)
set(CPACK_COMPONENT_ROS_DESCRIPTION
  "ROS 1 bridge of objmem-server
objmem-bridge forwards PointCloud2 topics (segmented objects, whole
frames, a camera's tracked frames with its pose from tf) to
objmem-server and publishes the answers as JSON and RViz markers; a
label topic teaches and corrects. A roscpp node over the C++ client.")
include(CPack)
