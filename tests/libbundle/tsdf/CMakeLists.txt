foreach(name tsdf_volume_test raycast_test)
  bundle_add_test(SOURCE ${name}.cc DEPS Bundle::tsdf)
endforeach()
bundle_add_test(SOURCE marching_cubes_test.cc DEPS Bundle::tsdf Bundle::io)
bundle_add_benchmark(SOURCE tsdf_benchmark.cc
  DEPS Bundle::tsdf Bundle::frames Bundle::io)
