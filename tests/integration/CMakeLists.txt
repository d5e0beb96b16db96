# End-to-end runs of the objrec program and of an installed objrec.
set(OBJREC_BIN $<TARGET_FILE:objrec>)
set(INTEGRATION_TMP ${PROJECT_BINARY_DIR}/test_tmp/integration)

add_test(NAME integration/cli_errors
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors_test.sh ${OBJREC_BIN} ${INTEGRATION_TMP}/cli_errors)
add_test(NAME integration/real_data
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/real_data_test.sh ${OBJREC_BIN} ${OBJREC_SHARED_DATA_DIR}
          ${INTEGRATION_TMP}/real_data)
set_tests_properties(integration/real_data PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME integration/recognize
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/recognize_test.sh ${OBJREC_BIN} ${OBJREC_SHARED_DATA_DIR}
          ${INTEGRATION_TMP}/recognize)
add_test(NAME integration/synth_and_segment
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/synth_segment_test.sh ${OBJREC_BIN} ${INTEGRATION_TMP}/synth)
add_test(NAME integration/install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${INTEGRATION_TMP}/install)
set_tests_properties(integration/install PROPERTIES TIMEOUT 600)
add_test(NAME integration/gallery
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gallery_test.sh ${OBJREC_BIN} ${INTEGRATION_TMP}/gallery)
add_test(NAME integration/learn
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/learn_test.sh ${OBJREC_BIN} ${INTEGRATION_TMP}/learn)
# ROS 1 (docs/ros.md): skipped (77) when objrec is built without it.
if(TARGET objrec_ros_node)
  set(OBJREC_ROS_NODE_BIN $<TARGET_FILE:objrec_ros_node>)
  set(OBJREC_ROS_TOOL_BIN $<TARGET_FILE:objrec_ros_tool>)
else()
  set(OBJREC_ROS_NODE_BIN none)
  set(OBJREC_ROS_TOOL_BIN none)
endif()
foreach(test ros_node ros_bag)
  add_test(NAME integration/${test}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${test}_test.sh ${OBJREC_BIN} ${OBJREC_ROS_NODE_BIN}
            ${OBJREC_ROS_TOOL_BIN} ${INTEGRATION_TMP}/${test})
  set_tests_properties(integration/${test} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
