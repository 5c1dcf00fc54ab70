# Finds Debian's ROS1 bag storage (librosbag-storage-dev, libsensor-msgs-dev,
# libnav-msgs-dev) and defines the imported target RosbagStorage::RosbagStorage.
#
# rosbag/bag.h pulls in ROS 2's pluginlib (for the encryptor plugins), so its include dirs
# (pluginlib, class_loader, rcpputils, rcutils, ament_index_cpp) must be on the path too.
find_path(RosbagStorage_INCLUDE_DIR rosbag/bag.h)
find_path(RosbagStorage_SENSOR_MSGS_DIR sensor_msgs/PointCloud2.h)
find_path(RosbagStorage_NAV_MSGS_DIR nav_msgs/Odometry.h)
find_path(RosbagStorage_PLUGINLIB_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
set(_rb_libs rosbag_storage roscpp_serialization rostime roslz4 cpp_common console_bridge)
set(RosbagStorage_LIBRARIES)
set(_rb_missing)
foreach(_l IN LISTS _rb_libs)
  find_library(RosbagStorage_${_l}_LIBRARY ${_l})
  if(RosbagStorage_${_l}_LIBRARY)
    list(APPEND RosbagStorage_LIBRARIES ${RosbagStorage_${_l}_LIBRARY})
  else()
    list(APPEND _rb_missing ${_l})
  endif()
endforeach()
find_package(Boost QUIET COMPONENTS filesystem)

set(_rb_inc_ok TRUE)
if(NOT RosbagStorage_INCLUDE_DIR OR NOT RosbagStorage_SENSOR_MSGS_DIR OR NOT RosbagStorage_NAV_MSGS_DIR
   OR NOT RosbagStorage_PLUGINLIB_DIR OR _rb_missing OR NOT Boost_FILESYSTEM_FOUND)
  set(_rb_inc_ok FALSE)
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(RosbagStorage REQUIRED_VARS RosbagStorage_INCLUDE_DIR
  RosbagStorage_SENSOR_MSGS_DIR RosbagStorage_NAV_MSGS_DIR RosbagStorage_PLUGINLIB_DIR _rb_inc_ok)

if(RosbagStorage_FOUND AND NOT TARGET RosbagStorage::RosbagStorage)
  add_library(RosbagStorage::RosbagStorage INTERFACE IMPORTED)
  set(_rb_dirs ${RosbagStorage_INCLUDE_DIR})
  foreach(_d pluginlib class_loader rcpputils rcutils ament_index_cpp)
    if(EXISTS ${RosbagStorage_INCLUDE_DIR}/${_d})
      list(APPEND _rb_dirs ${RosbagStorage_INCLUDE_DIR}/${_d})
    endif()
  endforeach()
  set_target_properties(RosbagStorage::RosbagStorage PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${_rb_dirs}"
    INTERFACE_LINK_LIBRARIES "${RosbagStorage_LIBRARIES};Boost::filesystem")
endif()
