include(ObjrecPCL)

objrec_add_library(features
  SRCS
    global_descriptor.cc
  PUBLIC_LINK objrec_core
  PRIVATE_LINK objrec::pcl)

objrec_add_test(global_descriptor_test SRCS global_descriptor_test.cc
  LINK objrec_features)
