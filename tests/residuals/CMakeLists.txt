foreach(name sparse_keypoint_residual_test noise_aware_keypoint_residual_test
             point_to_plane_residual_test
             photometric_residual_test)
  bundle_add_test(SOURCE ${name}.cc DEPS Bundle::residuals)
endforeach()
