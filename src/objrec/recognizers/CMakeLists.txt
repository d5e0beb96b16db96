objrec_add_library(recognizers
  SRCS
    blob.cc
    default_registry.cc
    registry.cc
    shape_recognizer.cc
  PUBLIC_LINK objrec_core objrec_features opencv_core)

objrec_add_test(registry_test SRCS registry_test.cc LINK objrec_recognizers)
objrec_add_test(blob_test SRCS blob_test.cc LINK objrec_recognizers)
objrec_add_test(shape_recognizer_test SRCS shape_recognizer_test.cc
  LINK objrec_recognizers objrec_segmentation objrec_synth objrec_io)
