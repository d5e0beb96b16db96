objrec_add_library(pipeline
  SRCS learning.cc recognition.cc recognition_model.cc views.cc
  PUBLIC_LINK objrec_core objrec_io objrec_segmentation objrec_recognizers
              objrec_gallery
              objrec_fusion)

objrec_add_test(learning_test SRCS learning_test.cc LINK objrec_pipeline)
objrec_add_test(views_test SRCS views_test.cc LINK objrec_pipeline objrec_synth)
objrec_add_test(recognition_test SRCS recognition_test.cc LINK objrec_pipeline objrec_synth)
