objrec_add_library(eval
  SRCS demo.cc fusion_eval.cc paired_comparison.cc segmentation_eval.cc views_eval.cc
  PUBLIC_LINK objrec_core objrec_recognizers objrec_fusion objrec_pipeline objrec_segmentation opencv_core
  PRIVATE_LINK objrec_features objrec_io objrec_synth objrec_gallery opencv_imgproc
               nlohmann_json::nlohmann_json)

objrec_add_test(segmentation_eval_test SRCS segmentation_eval_test.cc LINK objrec_eval objrec_io objrec_synth)
objrec_add_test(views_eval_test SRCS views_eval_test.cc LINK objrec_eval)
objrec_add_test(fusion_eval_test SRCS fusion_eval_test.cc LINK objrec_eval opencv_imgproc)
objrec_add_test(paired_comparison_test SRCS paired_comparison_test.cc LINK objrec_eval)
objrec_add_test(raw_frames_test SRCS raw_frames_test.cc LINK objrec_eval objrec_io objrec_segmentation)
