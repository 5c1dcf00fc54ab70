include(GoogleTest)

# Shared helpers (test data path, ground-truth loading); no PCL here.
add_library(ndtslam_testutil STATIC test_util.cpp)
target_link_libraries(ndtslam_testutil PUBLIC ndtslam_io ndtslam_core GTest::gtest)
target_compile_definitions(ndtslam_testutil PUBLIC
  NDTSLAM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  NDTSLAM_BINARY="$<TARGET_FILE:ndtslam_cli>")

function(ndtslam_test name)
  cmake_parse_arguments(ARG "NO_NATIVE" "" "" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ndtslam_testutil GTest::gtest_main ${ARG_UNPARSED_ARGUMENTS})
  if(ARG_NO_NATIVE)
    ndtslam_target_options(${name} NO_NATIVE)
  else()
    ndtslam_target_options(${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

ndtslam_test(test_core)
ndtslam_test(test_scan_queue)
ndtslam_test(test_io ndtslam_io)
ndtslam_test(test_ndt ndtslam_ndt)
ndtslam_test(test_verdict ndtslam_uncertainty)
ndtslam_test(test_calibration ndtslam_uncertainty)
ndtslam_test(test_sensor ndtslam_odometry)
ndtslam_test(test_vertical ndtslam_odometry ndtslam_sim ndtslam_io)
add_dependencies(test_ndt ndtslam_cli)
ndtslam_test(test_eval ndtslam_eval)
ndtslam_test(test_odometry ndtslam_odometry ndtslam_eval)
ndtslam_test(test_graph ndtslam_graph ndtslam_io)
ndtslam_test(test_urban ndtslam_buildings ndtslam_urban GDAL::GDAL ${GeographicLib_LIBRARIES})
add_dependencies(test_urban ndtslam_cli)
ndtslam_test(test_sim ndtslam_sim ndtslam_buildings ndtslam_urban ndtslam_odometry)
ndtslam_test(test_sim_realism ndtslam_sim ndtslam_odometry)
ndtslam_test(test_sim_street ndtslam_sim)
ndtslam_test(test_sim_ride ndtslam_sim)
target_link_libraries(test_sim_realism PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_sim_realism ndtslam_cli)
ndtslam_test(test_cli ndtslam_io ndtslam_pipeline)
add_dependencies(test_cli ndtslam_cli)
ndtslam_test(test_defaults ndtslam_io ndtslam_pipeline)
target_link_libraries(test_defaults PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_defaults ndtslam_cli)
ndtslam_test(test_hostile)
add_dependencies(test_hostile ndtslam_cli)
ndtslam_test(test_batch)
target_link_libraries(test_batch PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_batch ndtslam_cli)
# Batch through a real single-node Slurm started by the test (skipped, with the reason, where
# the Slurm packages are missing or the daemons cannot start).
add_test(NAME Slurm.BatchThroughSlurmEqualsLocal
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/slurm/batch_test.sh $<TARGET_FILE:ndtslam_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(Slurm.BatchThroughSlurmEqualsLocal PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
ndtslam_test(test_demo)
target_link_libraries(test_demo PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_demo ndtslam_cli)

# The reference: PCL's own NDT on the same input. Only this test includes PCL headers.
ndtslam_test(test_ndt_vs_pcl NO_NATIVE ndtslam_ndt ${PCL_LIBRARIES})
target_compile_options(test_ndt_vs_pcl PRIVATE -Wno-maybe-uninitialized)  # in PCL's templates
target_include_directories(test_ndt_vs_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_ndt_vs_pcl PRIVATE ${PCL_DEFINITIONS})

# ROS bags: the suite writes its bags with Debian's python3-rosbag (tests/data/bags/make_bags.py)
# in a fixture; without it the bag-file tests skip and say why.
find_program(NDTSLAM_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(_bags_dir "")
if(NDTSLAM_SYSTEM_PYTHON AND RosbagStorage_FOUND)
  execute_process(COMMAND ${NDTSLAM_SYSTEM_PYTHON} -c "import rosbag, sensor_msgs.msg, nav_msgs.msg, std_msgs.msg"
                  RESULT_VARIABLE _rosbag_py OUTPUT_QUIET ERROR_QUIET)
  if(_rosbag_py EQUAL 0)
    set(_bags_dir ${CMAKE_CURRENT_BINARY_DIR}/bags)
    add_test(NAME make_test_bags
             COMMAND ${NDTSLAM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/data/bags/make_bags.py ${_bags_dir})
    set_tests_properties(make_test_bags PROPERTIES FIXTURES_SETUP test_bags)
  else()
    message(STATUS "python3-rosbag not found: the ROS bag file tests will skip")
  endif()
endif()
add_executable(test_rosbag test_rosbag.cpp)
target_link_libraries(test_rosbag PRIVATE ndtslam_testutil ndtslam_io GTest::gtest_main)
target_compile_definitions(test_rosbag PRIVATE NDTSLAM_TEST_BAGS="${_bags_dir}")
ndtslam_target_options(test_rosbag)
add_dependencies(test_rosbag ndtslam_cli)
gtest_discover_tests(test_rosbag DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED test_bags)
ndtslam_test(test_pipeline ndtslam_pipeline ndtslam_io)
ndtslam_test(test_config ndtslam_pipeline)
ndtslam_test(test_report ndtslam_report)
ndtslam_test(test_realism ndtslam_eval ndtslam_sim)
target_link_libraries(test_realism PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_realism ndtslam_cli)
add_dependencies(test_pipeline ndtslam_cli)
ndtslam_test(test_docs ndtslam_io)
add_dependencies(test_docs ndtslam_cli)
# The Python module's tests (pytest), against the CLI on the same inputs: a ctest per file.
if(TARGET ndtslam_python)
  file(GLOB NDTSLAM_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(file ${NDTSLAM_PYTHON_TESTS})
    get_filename_component(area ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" area ${area})
    add_test(NAME Python.${area} COMMAND ${NDTSLAM_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
    set_tests_properties(Python.${area} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${NDTSLAM_PYTHON_DIR};NDTSLAM_CLI=$<TARGET_FILE:ndtslam_cli>;NDTSLAM_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data")
  endforeach()
endif()

# The ROS1 node against its own rosmaster (tests/ros/); skipped, saying why, without the node.
if(TARGET ndtslam_python)
  if(TARGET ndtslam_node)
    set(_node $<TARGET_FILE:ndtslam_node>)
  else()
    set(_node "")
  endif()
  add_test(NAME Ros.node COMMAND ${NDTSLAM_PYTHON_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/ros/test_node.py)
  set_tests_properties(Ros.node PROPERTIES
    ENVIRONMENT "PYTHONPATH=${NDTSLAM_NODE_PYTHONPATH}:${CMAKE_CURRENT_SOURCE_DIR}/ros:${NDTSLAM_PYTHON_DIR};NDTSLAM_CLI=$<TARGET_FILE:ndtslam_cli>;NDTSLAM_NODE=${_node}"
    SKIP_REGULAR_EXPRESSION "[0-9]+ skipped" RUN_SERIAL TRUE)
endif()

# The 3D viewer in headless Chromium (tests/view/); skipped, saying why, without chromium.
if(TARGET ndtslam_python)
  add_test(NAME View.page COMMAND ${NDTSLAM_PYTHON_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/view/test_view.py)
  set_tests_properties(View.page PROPERTIES
    ENVIRONMENT "NDTSLAM_CLI=$<TARGET_FILE:ndtslam_cli>;NDTSLAM_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data"
    SKIP_REGULAR_EXPRESSION "[0-9]+ skipped")
endif()
