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
ndtslam_test(test_io ndtslam_io)
ndtslam_test(test_ndt ndtslam_ndt)
ndtslam_test(test_verdict ndtslam_uncertainty)
ndtslam_test(test_sensor ndtslam_odometry)
ndtslam_test(test_vertical ndtslam_odometry ndtslam_sim)
add_dependencies(test_ndt ndtslam_cli)
ndtslam_test(test_eval ndtslam_eval)
ndtslam_test(test_odometry ndtslam_odometry ndtslam_eval)
ndtslam_test(test_graph ndtslam_graph ndtslam_io)
ndtslam_test(test_urban ndtslam_buildings ndtslam_urban GDAL::GDAL ${GeographicLib_LIBRARIES})
add_dependencies(test_urban ndtslam_cli)
ndtslam_test(test_sim ndtslam_sim ndtslam_buildings ndtslam_urban ndtslam_odometry)
ndtslam_test(test_cli ndtslam_io)
add_dependencies(test_cli ndtslam_cli)
ndtslam_test(test_defaults ndtslam_io)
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
add_dependencies(test_pipeline ndtslam_cli)
