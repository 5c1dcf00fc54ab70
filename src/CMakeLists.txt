# One static library a module; dependencies follow DESIGN.md (core < io, ndt < ... < app).
add_library(ndtslam_core STATIC core/point_cloud.cpp core/se3.cpp core/cloud_archive.cpp)
target_include_directories(ndtslam_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ndtslam_core PUBLIC Eigen3::Eigen)
ndtslam_target_options(ndtslam_core)

# PCL stays private to io: nothing that links ndtslam_io sees PCL headers.
add_library(ndtslam_io STATIC io/point_cloud_io.cpp io/trajectory_io.cpp io/gnss_io.cpp io/sequence.cpp
            io/pointcloud2.cpp io/point_fields.cpp io/reliability_csv.cpp io/files.cpp)
target_link_libraries(ndtslam_io PUBLIC ndtslam_core PRIVATE ${PCL_LIBRARIES} ${GeographicLib_LIBRARIES})
# ROS headers stay in the one file that reads bags.
if(RosbagStorage_FOUND)
  target_sources(ndtslam_io PRIVATE io/rosbag_io.cpp)
  target_link_libraries(ndtslam_io PRIVATE RosbagStorage::RosbagStorage)
else()
  target_sources(ndtslam_io PRIVATE io/rosbag_none.cpp)
endif()
target_include_directories(ndtslam_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS})
target_compile_definitions(ndtslam_io PRIVATE ${PCL_DEFINITIONS})
ndtslam_target_options(ndtslam_io NO_NATIVE)

add_library(ndtslam_ndt STATIC ndt/voxel_map.cpp ndt/registration.cpp ndt/line_search.cpp)
target_link_libraries(ndtslam_ndt PUBLIC ndtslam_core PRIVATE TBB::tbb nanoflann::nanoflann)
ndtslam_target_options(ndtslam_ndt)

add_library(ndtslam_eval STATIC eval/metrics.cpp)
target_link_libraries(ndtslam_eval PUBLIC ndtslam_io ndtslam_core)
ndtslam_target_options(ndtslam_eval)

add_library(ndtslam_uncertainty STATIC uncertainty/paper_model.cpp uncertainty/degeneracy.cpp
            uncertainty/verdict.cpp)
target_link_libraries(ndtslam_uncertainty PUBLIC ndtslam_ndt)
ndtslam_target_options(ndtslam_uncertainty)

add_library(ndtslam_odometry STATIC odometry/odometry.cpp odometry/ground.cpp odometry/sensor.cpp
            odometry/vertical.cpp)
target_link_libraries(ndtslam_odometry PUBLIC ndtslam_uncertainty ndtslam_ndt ndtslam_core)
ndtslam_target_options(ndtslam_odometry)

add_library(ndtslam_graph STATIC graph/pose_graph.cpp graph/slam.cpp)
target_link_libraries(ndtslam_graph PUBLIC ndtslam_odometry ndtslam_core PRIVATE Ceres::ceres)
ndtslam_target_options(ndtslam_graph)

# GDAL stays private to urban's reader.
add_library(ndtslam_urban STATIC urban/skyplot.cpp urban/buildings_io.cpp urban/traffic.cpp)
target_link_libraries(ndtslam_urban PUBLIC ndtslam_io ndtslam_core PRIVATE GDAL::GDAL ${GeographicLib_LIBRARIES})
target_include_directories(ndtslam_urban SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
ndtslam_target_options(ndtslam_urban)

# The simulator: Embree stays private to the ray caster.
add_library(ndtslam_sim STATIC sim/city.cpp sim/scenario.cpp sim/lidar.cpp sim/simulate.cpp)
target_link_libraries(ndtslam_sim PUBLIC ndtslam_urban ndtslam_io ndtslam_core
                      PRIVATE embree TBB::tbb nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES})
target_include_directories(ndtslam_sim SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
ndtslam_target_options(ndtslam_sim)

# The front door: odometry, graph and loops over a scan source, and the run's outputs.
add_library(ndtslam_pipeline STATIC pipeline/pipeline.cpp pipeline/outputs.cpp pipeline/sensor_choice.cpp)
target_link_libraries(ndtslam_pipeline PUBLIC ndtslam_graph ndtslam_odometry ndtslam_urban ndtslam_io ndtslam_core
                      PRIVATE nlohmann_json::nlohmann_json)
ndtslam_target_options(ndtslam_pipeline)

add_executable(ndtslam_cli app/main.cpp app/cmd_register.cpp app/cmd_eval.cpp app/cmd_run.cpp
               app/output.cpp app/progress.cpp app/run_config.cpp app/cmd_skyplot.cpp
               app/cmd_info.cpp app/cmd_simulate.cpp
               app/cmd_demo.cpp app/report.cpp app/cmd_calibrate.cpp app/steps.cpp
               app/cmd_batch.cpp)
set_target_properties(ndtslam_cli PROPERTIES OUTPUT_NAME ndtslam
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(ndtslam_cli PRIVATE ndtslam_pipeline ndtslam_io ndtslam_ndt ndtslam_eval ndtslam_odometry ndtslam_graph ndtslam_urban ndtslam_sim yaml-cpp CLI11::CLI11
                      nlohmann_json::nlohmann_json)
ndtslam_target_options(ndtslam_cli)
target_compile_definitions(ndtslam_cli PRIVATE NDTSLAM_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
