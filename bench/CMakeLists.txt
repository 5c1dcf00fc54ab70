# Benchmarks compare against PCL's NDT in the same run; configure with
#   cmake -B build-bench -DNDTSLAM_BUILD_BENCH=ON -DNDTSLAM_NATIVE=ON
add_library(ndtslam_bench_pcl STATIC pcl_ndt.cpp)
target_link_libraries(ndtslam_bench_pcl PUBLIC ndtslam_core PRIVATE ${PCL_LIBRARIES})
target_include_directories(ndtslam_bench_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(ndtslam_bench_pcl PRIVATE ${PCL_DEFINITIONS})
ndtslam_target_options(ndtslam_bench_pcl NO_NATIVE)
target_compile_options(ndtslam_bench_pcl PRIVATE -Wno-maybe-uninitialized)  # PCL templates

add_executable(bench_registration registration.cpp ../tests/test_util.cpp)
target_link_libraries(bench_registration PRIVATE ndtslam_bench_pcl ndtslam_ndt ndtslam_io
                      benchmark::benchmark)
target_include_directories(bench_registration PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(bench_registration PRIVATE
  NDTSLAM_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data" NDTSLAM_BINARY="")
ndtslam_target_options(bench_registration)
set_target_properties(bench_registration PROPERTIES OUTPUT_NAME registration)

add_executable(bench_pipeline pipeline.cpp)
target_link_libraries(bench_pipeline PRIVATE ndtslam_graph ndtslam_eval ndtslam_sim ndtslam_io ndtslam_urban)
ndtslam_target_options(bench_pipeline)
set_target_properties(bench_pipeline PROPERTIES OUTPUT_NAME pipeline)

add_executable(bench_skyplot skyplot.cpp)
target_link_libraries(bench_skyplot PRIVATE ndtslam_urban)
ndtslam_target_options(bench_skyplot)
set_target_properties(bench_skyplot PROPERTIES OUTPUT_NAME skyplot)

add_executable(bench_register_pairs register_pairs.cpp)
target_link_libraries(bench_register_pairs PRIVATE ndtslam_uncertainty ndtslam_io)
ndtslam_target_options(bench_register_pairs)
set_target_properties(bench_register_pairs PROPERTIES OUTPUT_NAME register_pairs)

add_executable(bench_sim_scan sim_scan.cpp)
target_link_libraries(bench_sim_scan PRIVATE ndtslam_sim TBB::tbb)
ndtslam_target_options(bench_sim_scan)
set_target_properties(bench_sim_scan PROPERTIES OUTPUT_NAME sim_scan)

add_executable(bench_long_drive long_drive.cpp)
target_link_libraries(bench_long_drive PRIVATE ndtslam_pipeline ndtslam_sim)
ndtslam_target_options(bench_long_drive)
set_target_properties(bench_long_drive PROPERTIES OUTPUT_NAME long_drive)
