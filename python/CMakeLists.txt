# The ndtslam Python module over the library: build/python/ndtslam*.so (PYTHONPATH=build/python),
# installed into the system Python's dist-packages. Debian's Python, not a pyenv or venv shim
# earlier on PATH: its numpy and pytest are the packaged ones (scripts/setup).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "pybind11 or the Python headers not found (scripts/setup installs them): no Python module")
  return()
endif()
# config.py runs inside the module: its text is compiled in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/config.py NDTSLAM_CONFIG_PY)
configure_file(config_py.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/config_py.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config.py)
pybind11_add_module(ndtslam_python module.cpp bind_config.cpp bind_match.cpp bind_pipeline.cpp bind_eval.cpp bind_urban.cpp bind_sim.cpp)
set_target_properties(ndtslam_python PROPERTIES OUTPUT_NAME ndtslam
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(ndtslam_python PRIVATE ndtslam_pipeline ndtslam_eval ndtslam_io ndtslam_uncertainty ndtslam_buildings ndtslam_sim
                      nlohmann_json::nlohmann_json)
ndtslam_target_options(ndtslam_python NO_NATIVE)
target_include_directories(ndtslam_python PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
# The stubs: ndtslam.pyi, then the configuration classes as the built module defines them.
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/ndtslam.pyi
                   COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/config_stubs.py
                           ${PROJECT_BINARY_DIR}/python ${CMAKE_CURRENT_SOURCE_DIR}/ndtslam.pyi
                           ${PROJECT_BINARY_DIR}/python/ndtslam.pyi
                   DEPENDS ndtslam_python config_stubs.py ndtslam.pyi VERBATIM)
add_custom_target(ndtslam_python_stubs ALL DEPENDS ${PROJECT_BINARY_DIR}/python/ndtslam.pyi)
set(NDTSLAM_PYTHON_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)
set(NDTSLAM_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
# Debian's Python looks in PREFIX/lib/python3.X/dist-packages for PREFIX /usr/local.
set(NDTSLAM_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "where cmake --install puts the Python module, relative to the prefix")
install(TARGETS ndtslam_python LIBRARY DESTINATION ${NDTSLAM_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES ${PROJECT_BINARY_DIR}/python/ndtslam.pyi DESTINATION ${NDTSLAM_PYTHON_INSTALL_DIR} COMPONENT python)
