objrec_add_library(synth
  SRCS object_model.cc render.cc scene.cc
  PUBLIC_LINK objrec_core opencv_imgproc
  PRIVATE_LINK opencv_calib3d)

objrec_add_test(object_model_test SRCS object_model_test.cc LINK objrec_synth)
objrec_add_test(scene_test SRCS scene_test.cc LINK objrec_synth)
objrec_add_test(render_test SRCS render_test.cc
  LINK objrec_synth opencv_features2d)
