bundle_add_test(SOURCE bundling_options_test.cc DEPS Bundle::bundling)
bundle_add_test(SOURCE bundling_summary_test.cc DEPS Bundle::bundling)
bundle_add_test(SOURCE bundler_test.cc
  DEPS bundle_testing_bundling Bundle::synth TIMEOUT 300)
bundle_add_test(SOURCE depth_timing_bundling_test.cc
  DEPS bundle_testing_bundling Bundle::synth TIMEOUT 300)
bundle_add_test(SOURCE depth_offset_test.cc
  DEPS bundle_testing_bundling Bundle::synth TIMEOUT 300)
bundle_add_test(SOURCE reconstruction_test.cc
  DEPS Bundle::bundling Bundle::synth Bundle::eval)
bundle_add_test(SOURCE chunk_solution_test.cc
  DEPS bundle_testing_bundling Bundle::synth TIMEOUT 300)
bundle_add_test(SOURCE frame_stage_test.cc DEPS bundle_testing_bundling)
bundle_add_test(SOURCE chunk_stage_test.cc DEPS bundle_testing_bundling)
bundle_add_test(SOURCE global_stage_test.cc DEPS bundle_testing_bundling)
bundle_add_test(SOURCE propagation_test.cc DEPS Bundle::bundling)
bundle_add_test(SOURCE refinement_stage_test.cc DEPS bundle_testing_bundling)
bundle_add_test(SOURCE chunk_shard_test.cc DEPS bundle_testing_bundling)
bundle_add_test(SOURCE sharded_bundling_test.cc DEPS bundle_testing_bundling
  TIMEOUT 300)
bundle_add_benchmark(SOURCE stages_benchmark.cc DEPS bundle_testing_bundling)
