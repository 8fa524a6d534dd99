bundle_add_test(SOURCE reconstruction_controller_test.cc
  DEPS Bundle::controllers bundle_testing_bundling Bundle::synth TIMEOUT 300)
bundle_add_test(SOURCE comparison_controller_test.cc
  DEPS Bundle::controllers bundle_testing_problem TIMEOUT 300)
bundle_add_test(SOURCE tracking_controller_test.cc
  DEPS Bundle::controllers bundle_testing_bundling bundle_testing_synth
  TIMEOUT 300)
bundle_add_test(SOURCE pair_matching_controller_test.cc
  DEPS Bundle::controllers bundle_testing_bundling bundle_testing_synth
  TIMEOUT 300)
bundle_add_test(SOURCE evaluation_controller_test.cc
  DEPS Bundle::controllers Bundle::io)
