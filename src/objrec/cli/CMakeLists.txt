add_executable(objrec main.cc)
target_link_libraries(objrec PRIVATE objrec_core CLI11::CLI11)
install(TARGETS objrec RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
