# libFuzzer harnesses (OBJREC_FUZZ=ON, clang): one program per input format,
# their seed corpora written by make_seeds at build time, and `fuzz_run`
# (scripts/fuzz.sh) to run each for FUZZ_SECONDS.
set(OBJREC_FUZZ_LIBS objrec_core objrec_io)

add_library(objrec_fuzz_flags INTERFACE)
target_include_directories(objrec_fuzz_flags INTERFACE ${PROJECT_SOURCE_DIR})
target_link_options(objrec_fuzz_flags INTERFACE -fsanitize=fuzzer)

function(objrec_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE objrec_fuzz_flags ${ARGN})
  list(APPEND OBJREC_FUZZERS ${name})
  set(OBJREC_FUZZERS ${OBJREC_FUZZERS} PARENT_SCOPE)
endfunction()

objrec_add_fuzzer(fuzz_pcd fuzz_pcd.cc objrec_io)
objrec_add_fuzzer(fuzz_camera_json fuzz_camera_json.cc objrec_io)
objrec_add_fuzzer(fuzz_frame_folder fuzz_frame_folder.cc objrec_io)
objrec_add_fuzzer(fuzz_image_crop fuzz_image_crop.cc objrec_io)
objrec_add_fuzzer(fuzz_dataset fuzz_dataset.cc objrec_io)
objrec_add_fuzzer(fuzz_recognizer_spec fuzz_recognizer_spec.cc objrec_recognizers)
objrec_add_fuzzer(fuzz_config fuzz_config.cc objrec_cli_config)
foreach(recognizer hs_histogram sift_match shape silhouette correlogram bow bow_fused)
  objrec_add_fuzzer(fuzz_load_${recognizer} fuzz_recognizer_load.cc objrec_recognizers
                    opencv_imgproc)
  target_compile_definitions(fuzz_load_${recognizer} PRIVATE
                             OBJREC_FUZZ_RECOGNIZER="${recognizer}")
endforeach()

objrec_add_fuzzer(fuzz_load_fusion fuzz_fusion_load.cc objrec_fusion)

add_executable(make_seeds make_seeds.cc)
target_include_directories(make_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(make_seeds PRIVATE objrec_io objrec_recognizers objrec_fusion opencv_imgcodecs
                      opencv_imgproc)

# The seed corpora, rewritten whenever make_seeds changes.
set(OBJREC_FUZZ_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_custom_command(OUTPUT ${OBJREC_FUZZ_SEEDS}/stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${OBJREC_FUZZ_SEEDS}
  COMMAND make_seeds ${OBJREC_FUZZ_SEEDS}
  COMMAND ${CMAKE_COMMAND} -E touch ${OBJREC_FUZZ_SEEDS}/stamp
  DEPENDS make_seeds
  COMMENT "writing the fuzz seed corpora")
add_custom_target(fuzz_seeds ALL DEPENDS ${OBJREC_FUZZ_SEEDS}/stamp)
add_custom_target(fuzzers ALL DEPENDS ${OBJREC_FUZZERS} fuzz_seeds)
