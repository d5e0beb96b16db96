# objrec_add_library(NAME SRCS ... PUBLIC_LINK ... PRIVATE_LINK ...)
# Creates the module library objrec_<NAME> (alias objrec::<NAME>), installs it
# and the public headers of its folder.
function(objrec_add_library name)
  cmake_parse_arguments(ARG "" "" "SRCS;PUBLIC_LINK;PRIVATE_LINK" ${ARGN})
  set(target objrec_${name})
  add_library(${target} ${ARG_SRCS})
  add_library(objrec::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name}
                        OUTPUT_NAME objrec_${name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/src>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LINK} PRIVATE ${ARG_PRIVATE_LINK})
  install(TARGETS ${target} EXPORT objrecTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  file(GLOB headers RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  list(FILTER headers EXCLUDE REGEX "(_internal|_test_util)\\.h$")
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/objrec/${name})
endfunction()

# objrec_add_test(NAME SRCS ... LINK ...)
# Builds one GoogleTest binary per test file, registered with ctest as
# <module>/<NAME>. OBJREC_SHARED_DATA_DIR points at ../shared/data.
function(objrec_add_test name)
  if(NOT OBJREC_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SRCS;LINK" ${ARGN})
  get_filename_component(module ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  set(target ${module}_${name})
  add_executable(${target} ${ARG_SRCS})
  target_link_libraries(${target} PRIVATE ${ARG_LINK} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    OBJREC_SHARED_DATA_DIR="${OBJREC_SHARED_DATA_DIR}"
    OBJREC_TEST_TMP_DIR="${PROJECT_BINARY_DIR}/test_tmp/${target}")
  add_test(NAME ${module}/${name} COMMAND ${target})
endfunction()
