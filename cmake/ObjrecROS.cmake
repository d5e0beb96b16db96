# ROS 1 (Debian 12's packages, scripts/install-deps.sh --ros) without catkin:
# the catkin CMake configurations Debian ships pull in ament and Python
# modules through pluginlib, so the few headers and libraries objrec needs
# are found directly, as for PCL. Sets OBJREC_ROS_FOUND and, when found,
# defines the imported target objrec::ros1 and OBJREC_ROS_GENCPP (the
# command that generates C++ service headers from a .srv file).
if(TARGET objrec::ros1)
  set(OBJREC_ROS_FOUND TRUE)
  return()
endif()
set(OBJREC_ROS_FOUND FALSE)
set(OBJREC_ROS_MISSING)
foreach(header ros/ros.h rosbag/bag.h message_filters/sync_policies/approximate_time.h
        sensor_msgs/Image.h sensor_msgs/CameraInfo.h sensor_msgs/PointCloud2.h
        std_msgs/String.h visualization_msgs/MarkerArray.h tf2_ros/buffer.h)
  string(MAKE_C_IDENTIFIER ${header} var)
  find_path(OBJREC_ROS_${var}_DIR ${header})
  if(NOT OBJREC_ROS_${var}_DIR)
    list(APPEND OBJREC_ROS_MISSING ${header})
  endif()
endforeach()
# Headers in folders of their own (the ROS 2 layout of pluginlib and
# class_loader, which rosbag_storage includes; xmlrpcpp).
set(_objrec_ros_extra_includes)
foreach(spec "pluginlib/class_loader.hpp;pluginlib" "class_loader/class_loader.hpp;class_loader"
        "XmlRpcValue.h;xmlrpcpp" "rcutils/types.h;rcutils" "rcpputils/filesystem_helper.hpp;rcpputils"
        "ament_index_cpp/get_package_prefix.hpp;ament_index_cpp")
  list(GET spec 0 header)
  list(GET spec 1 suffix)
  string(MAKE_C_IDENTIFIER ${header} var)
  find_path(OBJREC_ROS_${var}_DIR ${header} PATH_SUFFIXES ${suffix})
  if(OBJREC_ROS_${var}_DIR)
    list(APPEND _objrec_ros_extra_includes ${OBJREC_ROS_${var}_DIR})
  else()
    list(APPEND OBJREC_ROS_MISSING ${header})
  endif()
endforeach()
set(_objrec_ros_libs)
foreach(lib roscpp rosconsole roscpp_serialization rostime xmlrpcpp cpp_common
        rosbag_storage roslz4 message_filters tf2_ros tf2 console_bridge)
  find_library(OBJREC_ROS_${lib}_LIBRARY NAMES ${lib})
  if(OBJREC_ROS_${lib}_LIBRARY)
    list(APPEND _objrec_ros_libs ${OBJREC_ROS_${lib}_LIBRARY})
  else()
    list(APPEND OBJREC_ROS_MISSING lib${lib})
  endif()
endforeach()
# gencpp is a Python 3 program of Debian's python3-gencpp; its modules are in
# the system Python, not in a pyenv or venv that may come first on PATH.
find_program(OBJREC_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_file(OBJREC_ROS_GEN_CPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_path(OBJREC_ROS_GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
if(NOT OBJREC_ROS_PYTHON OR NOT OBJREC_ROS_GEN_CPP OR NOT OBJREC_ROS_GENCPP_TEMPLATES)
  list(APPEND OBJREC_ROS_MISSING "gencpp (python3-gencpp)")
endif()
find_package(Boost QUIET COMPONENTS system thread)
if(NOT Boost_FOUND)
  list(APPEND OBJREC_ROS_MISSING "Boost system/thread")
endif()
if(OBJREC_ROS_MISSING)
  return()
endif()
set(OBJREC_ROS_FOUND TRUE)

# Debian's message headers were generated for C++ before 20: they name
# `ContainerAllocator::template rebind<T>::other`, which C++20 removed from
# std::allocator. objrec is C++20, so the headers that do are copied into the
# build tree with the C++11 spelling that newer gencpp emits,
# `std::allocator_traits<ContainerAllocator>::template rebind_alloc<T>`, and
# that folder comes before /usr/include.
set(OBJREC_ROS_PATCHED_INCLUDE ${PROJECT_BINARY_DIR}/ros1_cxx20_include)
file(GLOB _objrec_ros_headers RELATIVE ${OBJREC_ROS_ros_ros_h_DIR}
     ${OBJREC_ROS_ros_ros_h_DIR}/ros/serialization.h
     ${OBJREC_ROS_ros_ros_h_DIR}/*_msgs/*.h ${OBJREC_ROS_ros_ros_h_DIR}/std_srvs/*.h
     ${OBJREC_ROS_ros_ros_h_DIR}/roscpp/*.h)
foreach(header ${_objrec_ros_headers})
  file(READ ${OBJREC_ROS_ros_ros_h_DIR}/${header} text)
  string(FIND "${text}" "template rebind<" at)
  if(at EQUAL -1)
    continue()
  endif()
  string(REPLACE "ContainerAllocator::template rebind<"
         "std::allocator_traits<ContainerAllocator>::template rebind_alloc<" text "${text}")
  string(REPLACE ">::other" ">" text "${text}")
  # Quoted includes of the header's own folder, which the copy is not in.
  get_filename_component(dir ${header} DIRECTORY)
  string(REGEX REPLACE "#include \"([^\"/]+)\"" "#include <${dir}/\\1>" text "${text}")
  file(WRITE ${OBJREC_ROS_PATCHED_INCLUDE}/${header}.new "${text}")
  file(COPY_FILE ${OBJREC_ROS_PATCHED_INCLUDE}/${header}.new ${OBJREC_ROS_PATCHED_INCLUDE}/${header}
       ONLY_IF_DIFFERENT)
  file(REMOVE ${OBJREC_ROS_PATCHED_INCLUDE}/${header}.new)
endforeach()
set(OBJREC_ROS_GENCPP ${OBJREC_ROS_PYTHON} ${OBJREC_ROS_GEN_CPP} -e ${OBJREC_ROS_GENCPP_TEMPLATES})
add_library(objrec::ros1 INTERFACE IMPORTED)
set_target_properties(objrec::ros1 PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${OBJREC_ROS_PATCHED_INCLUDE};${OBJREC_ROS_ros_ros_h_DIR};${_objrec_ros_extra_includes};${Boost_INCLUDE_DIRS}"
  INTERFACE_LINK_LIBRARIES "${_objrec_ros_libs};Boost::system;Boost::thread")
