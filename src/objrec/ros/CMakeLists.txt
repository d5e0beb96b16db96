# The ROS 1 adapter (docs/ros.md): built only when ROS 1 is found
# (OBJREC_WITH_ROS, cmake/ObjrecROS.cmake). ROS types stay in this folder;
# the installed header bag_reader.h speaks objrec only.

# objrec_ros/Learn (srv/Learn.srv) as C++ headers, with Debian's gencpp run
# directly (no catkin).
set(OBJREC_ROS_MSG_DIR ${CMAKE_CURRENT_BINARY_DIR}/msg_include)
set(_learn_headers ${OBJREC_ROS_MSG_DIR}/objrec_ros/Learn.h
    ${OBJREC_ROS_MSG_DIR}/objrec_ros/LearnRequest.h
    ${OBJREC_ROS_MSG_DIR}/objrec_ros/LearnResponse.h)
add_custom_command(
  OUTPUT ${_learn_headers}
  COMMAND ${OBJREC_ROS_GENCPP} ${CMAKE_CURRENT_SOURCE_DIR}/srv/Learn.srv
          -p objrec_ros -o ${OBJREC_ROS_MSG_DIR}/objrec_ros
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/srv/Learn.srv
  COMMENT "gencpp: objrec_ros/Learn service")
add_custom_target(objrec_ros_messages DEPENDS ${_learn_headers})

objrec_add_library(ros
  SRCS bag_reader.cc ros_conversions.cc
  PUBLIC_LINK objrec_core
  PRIVATE_LINK objrec_io objrec::ros1)

# The node and the helper program use the module's internal conversions
# (ros_conversions_internal.h) and the generated service headers.
foreach(program objrec_ros_node objrec_ros_tool)
  add_executable(${program} ${program}.cc)
  target_include_directories(${program} PRIVATE ${OBJREC_ROS_MSG_DIR})
  target_link_libraries(${program} PRIVATE objrec_ros objrec_io objrec::ros1 CLI11::CLI11)
  add_dependencies(${program} objrec_ros_messages)
endforeach()
# The node is the program objrec_ros.
set_target_properties(objrec_ros_node PROPERTIES OUTPUT_NAME objrec_ros)
target_link_libraries(objrec_ros_node PRIVATE objrec_pipeline objrec_cli_options)
install(TARGETS objrec_ros_node objrec_ros_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
