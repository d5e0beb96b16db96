objrec_add_library(gallery
  SRCS gallery.cc
  PUBLIC_LINK objrec_core
  PRIVATE_LINK objrec_io SQLiteCpp SQLite::SQLite3 nlohmann_json::nlohmann_json opencv_imgcodecs)

objrec_add_test(gallery_test SRCS gallery_test.cc LINK objrec_gallery objrec_io SQLite::SQLite3)
