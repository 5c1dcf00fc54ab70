<!-- ndtslam_node with RViz (ROS_PACKAGE_PATH=build/ros, see docs/ros.md).
     Live:   roslaunch ndtslam ndtslam.launch
     A bag:  roslaunch ndtslam ndtslam.launch bag:=/path/to/drive.bag
     The run configuration is a YAML file (config:=) with the keys of docs/config.md. -->
<launch>
  <arg name="points_topic" default="/velodyne_points"/>
  <arg name="config" default="" doc="run configuration YAML (docs/config.md); empty: default mode"/>
  <arg name="output_dir" default="" doc="write run's outputs here at shutdown"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="base_to_sensor" default="" doc="x,y,z,roll,pitch,yaw (m, deg); empty: from TF"/>
  <arg name="bag" default="" doc="play this bag (at its own rate, with its clock)"/>
  <arg name="rviz" default="true"/>

  <param name="use_sim_time" value="true" if="$(eval bag != '')"/>
  <node name="ndtslam" pkg="ndtslam" type="ndtslam_node" output="screen">
    <param name="points_topic" value="$(arg points_topic)"/>
    <param name="config" value="$(arg config)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="base_to_sensor" value="$(arg base_to_sensor)"/>
  </node>
  <node name="player" pkg="rosbag" type="play" args="--clock $(arg bag)" if="$(eval bag != '')" required="true"/>
  <node name="rviz" pkg="rviz" type="rviz" args="-d $(find ndtslam)/rviz/ndtslam.rviz" if="$(arg rviz)"/>
</launch>
