objrec_add_library(recognizers
  SRCS blob.cc default_registry.cc registry.cc bow_recognizer.cc intersection_svm.cc
  PUBLIC_LINK objrec_core objrec_features opencv_core
  PRIVATE_LINK opencv_imgproc ${LIBSVM_LIBRARY})
target_include_directories(objrec_recognizers PRIVATE ${LIBSVM_INCLUDE_DIR})

objrec_add_test(registry_test SRCS registry_test.cc LINK objrec_recognizers)
objrec_add_test(blob_test SRCS blob_test.cc LINK objrec_recognizers)
objrec_add_test(intersection_svm_test SRCS intersection_svm_test.cc LINK objrec_recognizers)
objrec_add_test(bow_recognizer_test SRCS bow_recognizer_test.cc
  LINK objrec_recognizers objrec_synth opencv_imgproc)
