objrec_add_library(recognizers
  SRCS blob.cc default_registry.cc registry.cc
  PUBLIC_LINK objrec_core opencv_core)

objrec_add_test(registry_test SRCS registry_test.cc LINK objrec_recognizers)
objrec_add_test(blob_test SRCS blob_test.cc LINK objrec_recognizers)
