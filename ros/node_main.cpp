// ndtslam_node: `ndtslam run` live on ROS1 (see docs/ros.md).
#include <ros/ros.h>

#include <iostream>

#include "ndtslam/core/error.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
    ros::init(argc, argv, "ndtslam");
    ros::NodeHandle nh, pnh("~");
    try {
        ndtslam::ros_node::Node node(nh, pnh, ndtslam::ros_node::readNodeParams(pnh));
        // Two callback threads: a service building the map does not hold up the scans'
        // callback, which only queues.
        ros::AsyncSpinner spinner(2);
        spinner.start();
        ros::waitForShutdown();
        spinner.stop();
        node.shutdown();
    } catch (const ndtslam::Error& e) {
        std::cerr << "ndtslam_node: " << e.what() << "\n";
        return 2;
    }
    return 0;
}
