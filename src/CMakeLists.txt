# One static library a module; dependencies follow DESIGN.md (core < io, ndt < ... < app).
# Each is exported as ndtslam::<module> (cmake/Install.cmake). Header-only dependencies that a
# module uses privately are build-only, so that users of the package need not find them.
set(NDTSLAM_LIBRARIES)
function(ndtslam_library name)
  add_library(ndtslam_${name} STATIC ${ARGN})
  set_target_properties(ndtslam_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME ndtslam_${name})
  add_library(ndtslam::${name} ALIAS ndtslam_${name})
  set(NDTSLAM_LIBRARIES ${NDTSLAM_LIBRARIES} ndtslam_${name} PARENT_SCOPE)
endfunction()

ndtslam_library(core core/point_cloud.cpp core/se3.cpp core/cloud_archive.cpp core/statistics.cpp core/interrupt.cpp)
target_include_directories(ndtslam_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ndtslam_core PUBLIC Eigen3::Eigen)
ndtslam_target_options(ndtslam_core)

# PCL stays private to io: nothing that links ndtslam_io sees PCL headers.
ndtslam_library(io io/point_cloud_io.cpp io/trajectory_io.cpp io/gnss_io.cpp io/sequence.cpp
                io/pointcloud2.cpp io/point_fields.cpp io/reliability_csv.cpp io/files.cpp)
target_link_libraries(ndtslam_io PUBLIC ndtslam_core PRIVATE ${GeographicLib_LIBRARIES})
target_include_directories(ndtslam_io SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
if(NDTSLAM_WITH_PCL)
  target_sources(ndtslam_io PRIVATE io/pcd_ply_pcl.cpp io/pcd_ply_check.cpp)
  target_link_libraries(ndtslam_io PRIVATE ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES})
  target_include_directories(ndtslam_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(ndtslam_io PRIVATE ${PCL_DEFINITIONS})
else()
  target_sources(ndtslam_io PRIVATE io/pcd_ply_none.cpp)
endif()
# ROS headers stay in the one file that reads bags.
if(RosbagStorage_FOUND)
  target_sources(ndtslam_io PRIVATE io/rosbag_io.cpp io/rosbag_write.cpp)
  target_link_libraries(ndtslam_io PRIVATE RosbagStorage::RosbagStorage)
else()
  target_sources(ndtslam_io PRIVATE io/rosbag_none.cpp)
endif()
ndtslam_target_options(ndtslam_io NO_NATIVE)

ndtslam_library(ndt ndt/voxel_map.cpp ndt/registration.cpp ndt/registration_setup.cpp ndt/line_search.cpp)
target_link_libraries(ndtslam_ndt PUBLIC ndtslam_core PRIVATE TBB::tbb $<BUILD_INTERFACE:nanoflann::nanoflann>)
ndtslam_target_options(ndtslam_ndt)

ndtslam_library(eval eval/metrics.cpp eval/summary.cpp eval/realism.cpp)
target_link_libraries(ndtslam_eval PUBLIC ndtslam_io ndtslam_core PRIVATE nlohmann_json::nlohmann_json)
ndtslam_target_options(ndtslam_eval)

ndtslam_library(uncertainty uncertainty/paper_model.cpp uncertainty/degeneracy.cpp uncertainty/verdict.cpp
                 uncertainty/calibration.cpp uncertainty/coverage.cpp uncertainty/run_settings.cpp)
target_link_libraries(ndtslam_uncertainty PUBLIC ndtslam_ndt PRIVATE nlohmann_json::nlohmann_json)
ndtslam_target_options(ndtslam_uncertainty)

ndtslam_library(odometry odometry/odometry.cpp odometry/preprocess.cpp odometry/odometry_config.cpp odometry/ground.cpp odometry/sensor.cpp odometry/vertical.cpp)
target_link_libraries(ndtslam_odometry PUBLIC ndtslam_uncertainty ndtslam_ndt ndtslam_core)
ndtslam_target_options(ndtslam_odometry)

ndtslam_library(graph graph/pose_graph.cpp graph/slam.cpp)
target_link_libraries(ndtslam_graph PUBLIC ndtslam_odometry ndtslam_core PRIVATE Ceres::ceres)
ndtslam_target_options(ndtslam_graph)

# Skyplot (eq 13-14), traffic density and the moving-object filter (odometry's interface).
ndtslam_library(urban urban/skyplot.cpp urban/traffic.cpp)
target_link_libraries(ndtslam_urban PUBLIC ndtslam_odometry ndtslam_io ndtslam_core)
ndtslam_target_options(ndtslam_urban)

# Building models: GDAL stays private to the reader.
if(NDTSLAM_WITH_BUILDINGS)
  ndtslam_library(buildings urban/buildings_io.cpp)
  target_link_libraries(ndtslam_buildings PUBLIC ndtslam_urban ndtslam_io
                        PRIVATE GDAL::GDAL ${GeographicLib_LIBRARIES} $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  target_include_directories(ndtslam_buildings SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
  ndtslam_target_options(ndtslam_buildings)
endif()

# The simulator: Embree stays private to the ray caster.
if(NDTSLAM_WITH_SIM)
  ndtslam_library(sim sim/city.cpp sim/city_ground.cpp sim/city_generate.cpp sim/city_texture.cpp sim/scenario.cpp sim/lidar.cpp sim/sensor_model.cpp sim/ride.cpp sim/simulate.cpp
                  sim/realism.cpp)
  target_link_libraries(ndtslam_sim PUBLIC ndtslam_urban ndtslam_io ndtslam_core ndtslam_eval ndtslam_odometry
                        PRIVATE embree TBB::tbb $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                        ${GeographicLib_LIBRARIES})
  target_include_directories(ndtslam_sim SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
  ndtslam_target_options(ndtslam_sim)
endif()

# The front door: odometry, graph and loops over a scan source, and the run's outputs.
ndtslam_library(pipeline pipeline/pipeline.cpp pipeline/run.cpp pipeline/outputs.cpp pipeline/sensor_choice.cpp
                pipeline/config_yaml.cpp pipeline/config_fields.cpp pipeline/config_validate.cpp)
target_link_libraries(ndtslam_pipeline PUBLIC ndtslam_graph ndtslam_odometry ndtslam_urban ndtslam_io ndtslam_core
                      PRIVATE yaml-cpp $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
ndtslam_target_options(ndtslam_pipeline)
# The study's report (report.html, summary.json) from the demo's finished outputs.
ndtslam_library(report report/report.cpp report/common.cpp report/scenarios.cpp report/findings.cpp
                report/versus.cpp report/realism.cpp report/calibration.cpp report/markdown.cpp)
target_link_libraries(ndtslam_report PUBLIC ndtslam_eval ndtslam_io ndtslam_core nlohmann_json::nlohmann_json)
ndtslam_target_options(ndtslam_report)
# The 3D viewer (view.html): its page script compiled in, three.js found at run time.
target_sources(ndtslam_report PRIVATE report/viewer.cpp report/viewer_data.cpp)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report/viewer_page.js NDTSLAM_VIEWER_PAGE_JS)
configure_file(report/viewer_page_js.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_page_js.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/viewer_page.js)
target_include_directories(ndtslam_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
if(NDTSLAM_HAVE_THREE)
  target_compile_definitions(ndtslam_report PRIVATE NDTSLAM_THREE_BUILD_DIR="${NDTSLAM_THREE_DIR}")
endif()

set(NDTSLAM_LIBRARIES ${NDTSLAM_LIBRARIES} PARENT_SCOPE)

if(NDTSLAM_BUILD_CLI)
  add_executable(ndtslam_cli app/main.cpp app/commands.cpp app/cmd_register.cpp app/cmd_eval.cpp app/cmd_run.cpp
                 app/output.cpp app/progress.cpp app/cmd_skyplot.cpp
                 app/cmd_info.cpp app/cmd_simulate.cpp app/cmd_demo.cpp
                 app/cmd_calibrate.cpp app/steps.cpp app/cmd_batch.cpp app/batch_manifest.cpp app/batch_aggregate.cpp app/cmd_realism.cpp app/cmd_view.cpp)
  set_target_properties(ndtslam_cli PROPERTIES OUTPUT_NAME ndtslam RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_link_libraries(ndtslam_cli PRIVATE ndtslam_pipeline ndtslam_report ndtslam_io ndtslam_ndt ndtslam_eval ndtslam_odometry
                        ndtslam_graph ndtslam_urban ndtslam_buildings ndtslam_sim yaml-cpp CLI11::CLI11
                        nlohmann_json::nlohmann_json)
  ndtslam_target_options(ndtslam_cli)
endif()
