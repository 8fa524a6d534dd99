# Helpers shared by the tests: temp folders, shared-data lookup, random poses,
# the dense room fixture (dense_room.h).
add_library(bundle_testing STATIC testing.cc dense_room.cc)
target_include_directories(bundle_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bundle_testing PUBLIC Bundle::geometry GTest::gtest)

# Synthetic bundling problems on the dense room (tests/testing/synthetic_bundle.h).
if(TARGET Bundle::bundle_problem)
  add_library(bundle_testing_problem STATIC synthetic_bundle.cc)
  target_link_libraries(bundle_testing_problem
    PUBLIC bundle_testing Bundle::bundle_problem)
endif()

# The synthetic scene as an in-memory fixture (tests/testing/synthetic.h).
if(TARGET Bundle::synth)
  add_library(bundle_testing_synth STATIC synthetic.cc)
  target_link_libraries(bundle_testing_synth PUBLIC bundle_testing Bundle::synth)
endif()

# Edited readers and the ATE of a bundling result (tests/testing/bundling.h).
if(TARGET Bundle::bundling)
  add_library(bundle_testing_bundling STATIC bundling.cc)
  target_link_libraries(bundle_testing_bundling
    PUBLIC bundle_testing Bundle::bundling Bundle::eval Bundle::synth
    opencv_core)
endif()
