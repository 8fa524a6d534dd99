foreach(name byte_io_test file_util_test interrupt_test parallel_for_test
    progress_test status_test string_util_test)
  bundle_add_test(SOURCE ${name}.cc DEPS Bundle::util)
endforeach()
