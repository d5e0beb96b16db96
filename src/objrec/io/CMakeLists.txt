objrec_add_library(io
  SRCS annotate.cc camera_json.cc camera_preset.cc dataset.cc file_internal.cc frame_io.cc image_io.cc input.cc output.cc
       pcd.cc result_json.cc text_file.cc
  PUBLIC_LINK objrec_core opencv_imgcodecs opencv_imgproc
  PRIVATE_LINK nlohmann_json::nlohmann_json)

objrec_add_test(camera_json_test SRCS camera_json_test.cc LINK objrec_io)
objrec_add_test(camera_preset_test SRCS camera_preset_test.cc LINK objrec_io)
objrec_add_test(dataset_test SRCS dataset_test.cc LINK objrec_io)
objrec_add_test(frame_io_test SRCS frame_io_test.cc LINK objrec_io)
objrec_add_test(image_io_test SRCS image_io_test.cc LINK objrec_io)
objrec_add_test(output_test SRCS output_test.cc LINK objrec_io)
objrec_add_test(text_file_test SRCS text_file_test.cc LINK objrec_io)
objrec_add_test(pcd_test SRCS pcd_test.cc LINK objrec_io)
