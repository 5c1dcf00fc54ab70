# Programs against the installed package:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-examples
cmake_minimum_required(VERSION 3.18)
project(ndtslam_examples LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(ndtslam 0.1 REQUIRED)

add_executable(register_pair register_pair.cpp)
target_link_libraries(register_pair PRIVATE ndtslam::uncertainty ndtslam::io)

add_executable(run_folder run_folder.cpp)
target_link_libraries(run_folder PRIVATE ndtslam::pipeline ndtslam::io)
