configure_file(version.h.in ${PROJECT_BINARY_DIR}/src/objrec/core/version.h @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/src/objrec/core/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/objrec/core)

objrec_add_library(core
  SRCS blob.cc camera.cc candidate.cc error.cc frame.cc logging.cc message.cc progress.cc random.cc
       scores.cc thread_pool.cc
  PUBLIC_LINK Eigen3::Eigen opencv_core spdlog::spdlog Threads::Threads
  PRIVATE_LINK opencv_calib3d)

objrec_add_test(blob_test SRCS blob_test.cc LINK objrec_core)
objrec_add_test(error_test SRCS error_test.cc LINK objrec_core)
objrec_add_test(camera_test SRCS camera_test.cc LINK objrec_core)
objrec_add_test(frame_test SRCS frame_test.cc LINK objrec_core)
objrec_add_test(message_test SRCS message_test.cc LINK objrec_core)
objrec_add_test(progress_test SRCS progress_test.cc LINK objrec_core)
objrec_add_test(scores_test SRCS scores_test.cc LINK objrec_core)
objrec_add_test(thread_pool_test SRCS thread_pool_test.cc LINK objrec_core)
