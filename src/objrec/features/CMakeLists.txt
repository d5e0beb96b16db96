include(ObjrecPCL)

objrec_add_library(features
  SRCS
    bag_of_words.cc
    dense_keypoints.cc
    global_descriptor.cc
    image_rotation.cc
    local_descriptors.cc
  PUBLIC_LINK objrec_core opencv_core
  PRIVATE_LINK opencv_imgproc opencv_features2d objrec::pcl)

objrec_add_test(global_descriptor_test SRCS global_descriptor_test.cc
  LINK objrec_features)
objrec_add_test(dense_keypoints_test SRCS dense_keypoints_test.cc
  LINK objrec_features opencv_imgproc)
objrec_add_test(local_descriptors_test SRCS local_descriptors_test.cc
  LINK objrec_features opencv_imgproc)
objrec_add_test(bag_of_words_test SRCS bag_of_words_test.cc
  LINK objrec_features opencv_imgproc)
