# pipescan_ros: missions to and from ROS 1 bags, with Debian's rosbag storage library, tf2 (the
# poses of an imported bag) and message packages (ros-*-msgs). Linked by file: rosbag_storage.pc
# asks for ROS 1's pluginlib, which
# Debian ships in its ROS 2 layout (headers under pluginlib/pluginlib/), so the include
# folders are named here. Not installed: only the command's module uses it.
foreach(_lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge tf2)
  find_library(PIPESCAN_ROS_${_lib} ${_lib} REQUIRED)
  list(APPEND _pipescan_ros_libs ${PIPESCAN_ROS_${_lib}})
endforeach()
find_package(Boost REQUIRED)
add_library(pipescan_ros STATIC src/MissionBag.cpp src/BagImport.cpp src/BagPoses.cpp
  src/CloudMessage.cpp)
add_library(pipescan::ros ALIAS pipescan_ros)
target_include_directories(pipescan_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(pipescan_ros SYSTEM PRIVATE /usr/include/pluginlib
  /usr/include/class_loader /usr/include/rcutils /usr/include/rcpputils
  /usr/include/ament_index_cpp ${Boost_INCLUDE_DIRS})
target_link_libraries(pipescan_ros PUBLIC pipescan::core PRIVATE ${_pipescan_ros_libs})
pipescan_target_options(pipescan_ros)
