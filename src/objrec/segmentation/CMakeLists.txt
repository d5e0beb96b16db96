include(ObjrecPCL)

objrec_add_library(segmentation
  SRCS segmenter.cc object_merge.cc pcl_pipeline.cc
  PUBLIC_LINK objrec_core
  PRIVATE_LINK opencv_imgproc opencv_imgcodecs objrec::pcl)

objrec_add_test(segmenter_test SRCS segmenter_test.cc LINK objrec_segmentation objrec_synth)
