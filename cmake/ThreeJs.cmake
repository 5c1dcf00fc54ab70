# three.js for `ndtslam view`, from the npm registry at configure time: the package's tarball,
# checked against its published SHA-512 (npm's `integrity`). build/three/ then holds
# three.core.js, three.module.js, OrbitControls.js and three.js's LICENSE; the install puts them
# in share/ndtslam/three. Without a network the viewer is left out with a message, and `view`
# says so.
set(NDTSLAM_THREE_VERSION 0.187.0)
set(NDTSLAM_THREE_SHA512
    422bbb47e0a687c0acb59b18d6e24e4969d595fa3b66d34b57b985f0996d9372c1dc0b43bbd71166572744a90093c638cfa28ac37e73ed8ed4addee3598f1eb4)
set(NDTSLAM_THREE_DIR ${PROJECT_BINARY_DIR}/three)
set(_files build/three.core.js build/three.module.js examples/jsm/controls/OrbitControls.js LICENSE)
set(_have ON)
foreach(f IN LISTS _files)
  get_filename_component(_name ${f} NAME)
  if(NOT EXISTS ${NDTSLAM_THREE_DIR}/${_name})
    set(_have OFF)
  endif()
endforeach()
if(NOT _have)
  set(_tgz ${PROJECT_BINARY_DIR}/three-${NDTSLAM_THREE_VERSION}.tgz)
  # The hash is checked here rather than by EXPECTED_HASH, which makes a failed download a
  # configuration error instead of a build without the viewer.
  file(DOWNLOAD https://registry.npmjs.org/three/-/three-${NDTSLAM_THREE_VERSION}.tgz ${_tgz}
       STATUS _status TLS_VERIFY ON)
  list(GET _status 0 _code)
  if(_code EQUAL 0)
    file(SHA512 ${_tgz} _got)
    if(NOT _got STREQUAL NDTSLAM_THREE_SHA512)
      set(_code 1)
      set(_status "SHA-512 ${_got} is not the package's")
    endif()
  endif()
  if(_code EQUAL 0)
    file(ARCHIVE_EXTRACT INPUT ${_tgz} DESTINATION ${PROJECT_BINARY_DIR}/three-package)
    file(MAKE_DIRECTORY ${NDTSLAM_THREE_DIR})
    foreach(f IN LISTS _files)
      file(COPY ${PROJECT_BINARY_DIR}/three-package/package/${f} DESTINATION ${NDTSLAM_THREE_DIR})
    endforeach()
    file(REMOVE_RECURSE ${PROJECT_BINARY_DIR}/three-package)
    file(REMOVE ${_tgz})
    set(_have ON)
  else()
    file(REMOVE ${_tgz})
    message(WARNING "three.js ${NDTSLAM_THREE_VERSION} could not be fetched from the npm registry (${_status}): "
                    "`ndtslam view` is left out")
  endif()
endif()
set(NDTSLAM_HAVE_THREE ${_have})
if(NDTSLAM_HAVE_THREE)
  install(DIRECTORY ${NDTSLAM_THREE_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ndtslam/three)
endif()
