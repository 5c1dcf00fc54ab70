# `cmake --install`: the headers of the parts built, the static libraries, ndtslamConfig.cmake
# with ndtslam:: targets, the program and the data its demo reads.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_headers core io ndt uncertainty odometry graph eval urban pipeline report)
if(NDTSLAM_WITH_SIM)
  list(APPEND _headers sim)
endif()
foreach(_m IN LISTS _headers)
  install(DIRECTORY include/ndtslam/${_m} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ndtslam
          PATTERN buildings_io.hpp EXCLUDE)
endforeach()
if(NDTSLAM_WITH_BUILDINGS)
  install(FILES include/ndtslam/urban/buildings_io.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ndtslam/urban)
endif()

set(_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/ndtslam)
install(TARGETS ${NDTSLAM_LIBRARIES} EXPORT ndtslamTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ndtslamTargets NAMESPACE ndtslam:: DESTINATION ${_cmakedir})
configure_package_config_file(cmake/ndtslamConfig.cmake.in ${PROJECT_BINARY_DIR}/ndtslamConfig.cmake
                              INSTALL_DESTINATION ${_cmakedir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ndtslamConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ndtslamConfig.cmake ${PROJECT_BINARY_DIR}/ndtslamConfigVersion.cmake
              cmake/FindRosbagStorage.cmake DESTINATION ${_cmakedir})

# The demo's data: the KITTI 00 frames and the paper's published tables. The program looks
# for share/ndtslam/data beside itself or one folder up, so the build tree gets the same link.
if(NDTSLAM_BUILD_CLI)
  install(TARGETS ndtslam_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY tests/data/kitti00/seq DESTINATION ${CMAKE_INSTALL_DATADIR}/ndtslam/data/kitti00)
  install(DIRECTORY tests/data/paper DESTINATION ${CMAKE_INSTALL_DATADIR}/ndtslam/data)
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/ndtslam)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/tests/data ${PROJECT_BINARY_DIR}/share/ndtslam/data SYMBOLIC)
endif()
