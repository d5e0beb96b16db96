# The checked --config reader and the option helpers it uses, apart so that
# the config fuzz harness links them without the commands.
add_library(objrec_cli_config STATIC config_file.cc option_checks.cc)
target_include_directories(objrec_cli_config PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(objrec_cli_config PUBLIC objrec_io CLI11::CLI11)
# The option bindings every command shares (segmentation and crop options
# under their field names), also used by the ROS node for its parameters.
add_library(objrec_cli_options STATIC options.cc)
target_link_libraries(objrec_cli_options PUBLIC objrec_cli_config objrec_segmentation)

add_executable(objrec
  main.cc bag_input.cc few_views_args.cc synth_writer.cc info_command.cc synth_command.cc demo_command.cc
  segment_command.cc eval_command.cc eval_fusion_command.cc recognize_command.cc
  gallery_command.cc learn_command.cc train_command.cc progress.cc)
target_link_libraries(objrec PRIVATE objrec_cli_options objrec_cli_config
  objrec_core objrec_io objrec_synth objrec_segmentation objrec_eval objrec_pipeline objrec_recognizers
  objrec_gallery
  CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS objrec RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(OBJREC_ROS_FOUND)
  # --bag input (recognize, learn).
  target_link_libraries(objrec PRIVATE objrec_ros)
  target_compile_definitions(objrec PRIVATE OBJREC_WITH_ROS=1)
endif()
