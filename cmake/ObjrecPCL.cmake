# PCL without PCLConfig.cmake: Debian's PCL config drags in VTK (and through
# it MPI), which objrec never uses and which fails to configure on a plain
# machine. objrec needs only a few header-and-library components, found
# directly. Defines the imported target objrec::pcl.
if(TARGET objrec::pcl)
  return()
endif()
find_path(OBJREC_PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.11 REQUIRED)
find_path(OBJREC_FLANN_INCLUDE_DIR flann/flann.hpp REQUIRED)
find_package(Boost REQUIRED)
set(_objrec_pcl_libs)
foreach(component common kdtree search filters sample_consensus segmentation features)
  find_library(OBJREC_PCL_${component}_LIBRARY NAMES pcl_${component} REQUIRED)
  list(APPEND _objrec_pcl_libs ${OBJREC_PCL_${component}_LIBRARY})
endforeach()
find_library(OBJREC_FLANN_LIBRARY NAMES flann_cpp REQUIRED)
find_library(OBJREC_LZ4_LIBRARY NAMES lz4 REQUIRED)
add_library(objrec::pcl INTERFACE IMPORTED)
set_target_properties(objrec::pcl PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${OBJREC_PCL_INCLUDE_DIR};${OBJREC_FLANN_INCLUDE_DIR};${Boost_INCLUDE_DIRS}"
  INTERFACE_LINK_LIBRARIES "${_objrec_pcl_libs};${OBJREC_FLANN_LIBRARY};${OBJREC_LZ4_LIBRARY};Eigen3::Eigen")
