cmake_minimum_required(VERSION 3.22)
project(objrec VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OBJREC_BUILD_TESTS "Build the unit and integration tests" ON)
option(OBJREC_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
option(OBJREC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OBJREC_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang; see make fuzz)" OFF)
# Module libraries are shared so that PCL and libsvm stay private link
# dependencies: a project using objrec never has to find them.
option(BUILD_SHARED_LIBS "Build the module libraries as shared libraries" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(OBJREC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  # Under AddressSanitizer Eigen switches to its own aligned allocator, while
  # the (uninstrumented) PCL libraries use malloc: memory that one side
  # allocates and the other frees inline would not match. Malloc is 16-byte
  # aligned on x86-64 with or without ASan, so keep Eigen on malloc.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OBJREC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "OBJREC_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every library, plus both sanitizers; the
  # harnesses add -fsanitize=fuzzer (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

include(GNUInstallDirs)
# Relative, so that the installed tree works under any --prefix.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d flann ml)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(SQLiteCpp REQUIRED)
# libsvm ships neither a pkg-config file nor a CMake package.
find_library(LIBSVM_LIBRARY NAMES svm REQUIRED)
find_path(LIBSVM_INCLUDE_DIR NAMES svm.h PATH_SUFFIXES libsvm REQUIRED)

if(OBJREC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

# ROS 1 (docs/ros.md): the objrec_ros node, the objrec_ros library (bag
# reader) and recognize/learn --bag. AUTO builds them when Debian's ROS 1
# packages are installed (scripts/install-deps.sh --ros).
set(OBJREC_WITH_ROS AUTO CACHE STRING "Build the ROS 1 adapter: AUTO, ON or OFF")
set_property(CACHE OBJREC_WITH_ROS PROPERTY STRINGS AUTO ON OFF)
set(OBJREC_ROS_FOUND FALSE)
if(NOT OBJREC_WITH_ROS STREQUAL "OFF")
  include(${PROJECT_SOURCE_DIR}/cmake/ObjrecROS.cmake)
  if(OBJREC_ROS_FOUND)
    message(STATUS "ROS 1 found: building the objrec_ros node and --bag input")
  elseif(OBJREC_WITH_ROS STREQUAL "ON")
    message(FATAL_ERROR "OBJREC_WITH_ROS=ON but ROS 1 is incomplete, missing: "
                        "${OBJREC_ROS_MISSING} (scripts/install-deps.sh --ros)")
  else()
    message(STATUS "ROS 1 not found (missing ${OBJREC_ROS_MISSING}): no objrec_ros "
                   "node; scripts/install-deps.sh --ros installs it")
  endif()
endif()

# Where tests and benchmarks look for the real data sets.
get_filename_component(OBJREC_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(ObjrecHelpers)

add_subdirectory(src/objrec)
if(OBJREC_BUILD_TESTS)
  add_subdirectory(tests/integration)
endif()
if(OBJREC_FUZZ)
  add_subdirectory(fuzz)
endif()
if(OBJREC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Installation: the library, its headers and a CMake package so that another
# project can find_package(objrec) and link objrec::objrec.
include(CMakePackageConfigHelpers)
install(EXPORT objrecTargets NAMESPACE objrec::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/objrec)
configure_package_config_file(cmake/objrecConfig.cmake.in
  ${PROJECT_BINARY_DIR}/objrecConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/objrec)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/objrecConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/objrecConfig.cmake
              ${PROJECT_BINARY_DIR}/objrecConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/objrec)
