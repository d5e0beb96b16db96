objrec_add_library(eval
  SRCS segmentation_eval.cc
  PUBLIC_LINK objrec_core)

objrec_add_test(segmentation_eval_test SRCS segmentation_eval_test.cc LINK objrec_eval)
