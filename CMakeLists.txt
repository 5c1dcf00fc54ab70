cmake_minimum_required(VERSION 3.18)
project(ndtslam VERSION 0.1.0 LANGUAGES C CXX)  # C: VTK (pulled in by PCL io) looks for MPI_C

option(NDTSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NDTSLAM_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(NDTSLAM_WITH_ROSBAG "Read and write ROS1 bags (librosbag-storage-dev)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CompilerOptions)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nanoflann REQUIRED)
# GeographicLib (geodetic -> local ENU) ships only a find module on Debian.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(Ceres 2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(GDAL CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)  # ray casting in the simulator
# PCL is used only behind the io boundary (PCD/PLY) and as the reference NDT in tests/bench.
find_package(PCL 1.10 REQUIRED COMPONENTS common io registration)
if(NDTSLAM_WITH_ROSBAG)
  find_package(RosbagStorage)
  if(NOT RosbagStorage_FOUND)
    message(WARNING "ROS bag libraries not found (scripts/setup installs them): building without ROS bag support")
  endif()
endif()

add_subdirectory(src)

if(NDTSLAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(NDTSLAM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
install(TARGETS ndtslam_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
