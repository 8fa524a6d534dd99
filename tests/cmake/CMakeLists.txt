# Proves an outside CMake project can find_package(bundlekit) and link
# Bundle:: targets from an installed tree.
# The installed static libraries of a sanitized build need the sanitizer
# runtime of the same compiler in whatever links them.
set(consumer_link_flags "")
if(BUNDLE_SANITIZE)
  set(consumer_link_flags "-fsanitize=${BUNDLE_SANITIZE}")
endif()
add_test(NAME cmake/find_package_test
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_test
    -DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DCONSUMER_LINK_FLAGS=${consumer_link_flags}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package_test.cmake)
set_tests_properties(cmake/find_package_test PROPERTIES TIMEOUT 300)
