objrec_add_library(recognizers
  SRCS
    bow_recognizer.cc
    correlogram.cc
    default_registry.cc
    hs_histogram.cc
    intersection_svm.cc
    kd_tree_internal.cc
    recognizer.cc
    registry.cc
    shape_recognizer.cc
    sift_match.cc
    silhouette.cc
  PUBLIC_LINK objrec_core objrec_features opencv_core
  PRIVATE_LINK opencv_imgproc opencv_features2d opencv_flann opencv_calib3d ${LIBSVM_LIBRARY})
target_include_directories(objrec_recognizers PRIVATE ${LIBSVM_INCLUDE_DIR})

objrec_add_test(recognizer_test SRCS recognizer_test.cc LINK objrec_recognizers)
objrec_add_test(registry_test SRCS registry_test.cc LINK objrec_recognizers)
objrec_add_test(nearest_views_test SRCS nearest_views_test.cc LINK objrec_recognizers)
objrec_add_test(kd_tree_internal_test SRCS kd_tree_internal_test.cc
  LINK objrec_recognizers opencv_flann)
objrec_add_test(shape_recognizer_test SRCS shape_recognizer_test.cc
  LINK objrec_recognizers objrec_segmentation objrec_synth objrec_io)
objrec_add_test(hs_histogram_test SRCS hs_histogram_test.cc
  LINK objrec_recognizers objrec_io opencv_imgproc)
objrec_add_test(sift_match_test SRCS sift_match_test.cc
  LINK objrec_recognizers objrec_io objrec_synth objrec_segmentation opencv_imgproc
       opencv_calib3d)
objrec_add_test(intersection_svm_test SRCS intersection_svm_test.cc LINK objrec_recognizers)
objrec_add_test(silhouette_test SRCS silhouette_test.cc LINK objrec_recognizers opencv_imgproc)
objrec_add_test(correlogram_test SRCS correlogram_test.cc LINK objrec_recognizers opencv_imgproc)
objrec_add_test(bow_recognizer_test SRCS bow_recognizer_test.cc
  LINK objrec_recognizers objrec_synth opencv_imgproc)
