<?xml version="1.0"?>
<!-- Makes the build's ros/ folder a ROS package, so that roslaunch finds ndtslam_node there
     (ROS_PACKAGE_PATH=build/ros; CMake puts the node, launch/ and rviz/ beside this file). -->
<package format="2">
  <name>ndtslam</name>
  <version>0.1.0</version>
  <description>NDT graph SLAM as a ROS1 node: odometry, TF, path, map and diagnostics.</description>
  <maintainer email="ndtslam@example.org">ndtslam</maintainer>
  <license>BSD-3-Clause</license>
  <depend>roscpp</depend>
  <depend>tf2_ros</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <exec_depend>rosbag</exec_depend>
</package>
