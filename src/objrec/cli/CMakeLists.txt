add_executable(objrec
  main.cc config_file.cc options.cc synth_writer.cc info_command.cc synth_command.cc demo_command.cc
  segment_command.cc eval_command.cc recognize_command.cc)
target_link_libraries(objrec PRIVATE
  objrec_core objrec_io objrec_synth objrec_segmentation objrec_eval objrec_pipeline objrec_recognizers
  CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS objrec RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
