bundle_add_library(NAME util
  SOURCES file_util.cc interrupt.cc parallel_for.cc progress.cc status.cc
    string_util.cc byte_io.cc
  PUBLIC_DEPS glog::glog OpenMP::OpenMP_CXX)
