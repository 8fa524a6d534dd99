bundle_add_test(SOURCE icp_options_test.cc DEPS Bundle::registration)
bundle_add_test(SOURCE icp_frame_test.cc DEPS Bundle::registration)
bundle_add_test(SOURCE sampling_test.cc DEPS Bundle::registration)
bundle_add_test(SOURCE association_test.cc DEPS Bundle::registration)
bundle_add_test(SOURCE icp_test.cc DEPS Bundle::registration)
bundle_add_test(SOURCE icp_metric_test.cc DEPS Bundle::registration
  TIMEOUT 300)
bundle_add_benchmark(SOURCE icp_benchmark.cc DEPS Bundle::registration)
