bundle_add_test(SOURCE reconstruction_controller_test.cc
  DEPS Bundle::controllers bundle_testing_bundling Bundle::synth TIMEOUT 300)
