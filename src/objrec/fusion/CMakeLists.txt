objrec_add_library(fusion
  SRCS augment.cc classifier.cc cross_validation.cc fusion_model.cc ml_models.cc
       score_features.cc stacking.cc
  PUBLIC_LINK objrec_core objrec_recognizers opencv_core
  PRIVATE_LINK objrec_features opencv_imgproc opencv_ml ${LIBSVM_LIBRARY})
target_include_directories(objrec_fusion PRIVATE ${LIBSVM_INCLUDE_DIR})

objrec_add_test(score_features_test SRCS score_features_test.cc LINK objrec_fusion)
objrec_add_test(classifier_test SRCS classifier_test.cc
  LINK objrec_fusion ${LIBSVM_LIBRARY})
if(TARGET fusion_classifier_test)
  # The test compares the SVM's probabilities with libsvm's own.
  target_include_directories(fusion_classifier_test PRIVATE
    ${LIBSVM_INCLUDE_DIR})
endif()
objrec_add_test(ml_models_test SRCS ml_models_test.cc LINK objrec_fusion opencv_ml)
objrec_add_test(cross_validation_test SRCS cross_validation_test.cc
  LINK objrec_fusion)
objrec_add_test(fusion_model_test SRCS fusion_model_test.cc LINK objrec_fusion)
objrec_add_test(stacking_test SRCS stacking_test.cc LINK objrec_fusion)
objrec_add_test(fusion_synthetic_test SRCS fusion_synthetic_test.cc
  LINK objrec_fusion objrec_synth opencv_imgproc)
