# Google Benchmark programs. Build in Release (the default build type).
add_executable(segmentation_bench segmentation_bench.cc)
target_link_libraries(segmentation_bench PRIVATE objrec_segmentation objrec_io benchmark::benchmark)
target_compile_definitions(segmentation_bench PRIVATE
  OBJREC_SHARED_DATA_DIR="${OBJREC_SHARED_DATA_DIR}")

add_executable(shape_bench shape_bench.cc)
target_link_libraries(shape_bench PRIVATE objrec_recognizers objrec_segmentation objrec_synth benchmark::benchmark)
add_executable(recognizers_bench recognizers_bench.cc)
target_link_libraries(recognizers_bench PRIVATE objrec_recognizers objrec_io objrec_pipeline
  objrec_eval
  benchmark::benchmark)
target_compile_definitions(recognizers_bench PRIVATE
  OBJREC_SHARED_DATA_DIR="${OBJREC_SHARED_DATA_DIR}")
add_executable(bow_bench bow_bench.cc)
target_link_libraries(bow_bench PRIVATE objrec_recognizers objrec_io benchmark::benchmark)
target_compile_definitions(bow_bench PRIVATE
  OBJREC_SHARED_DATA_DIR="${OBJREC_SHARED_DATA_DIR}")
add_executable(pipeline_bench pipeline_bench.cc)
target_link_libraries(pipeline_bench PRIVATE objrec_pipeline objrec_synth benchmark::benchmark)
# bench/add_object.h
target_include_directories(pipeline_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(recognizers_bench PRIVATE ${PROJECT_SOURCE_DIR})
