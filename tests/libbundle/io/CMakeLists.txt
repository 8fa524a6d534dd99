foreach(name camera_presets_test config_test folder_sequences_test image_io_test
             ply_test sens_io_test trajectory_io_test tum_sequence_test)
  bundle_add_test(SOURCE ${name}.cc DEPS Bundle::io opencv_imgcodecs opencv_imgproc)
endforeach()
bundle_add_test(SOURCE bundle_problem_io_test.cc
  DEPS Bundle::problem_io bundle_testing_problem)
bundle_add_benchmark(SOURCE sequence_benchmark.cc DEPS Bundle::io)
