# SPDX-License-Identifier: Apache-2.0
# ptmkit_test_support: the tests' one support home (headers ptm_test/*.hpp, namespace ptm::test): the
# synthetic PTMs and HSH files every test suite and benchmark builds on (synthetic.hpp, relief.hpp),
# the JPEG maker (jpeg.hpp), the temporary folder (temp_dir.hpp), a call measured in a forked child
# (child_run.hpp), the real data's location (test_data.hpp) and the SIMD levels to iterate over
# (simd_levels.hpp). Static, linked to the core; not installed.
add_library(ptmkit_test_support STATIC src/synthetic.cpp src/relief.cpp src/jpeg.cpp src/child_run.cpp)
target_include_directories(ptmkit_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ptmkit_test_support PUBLIC ptmkit::core PRIVATE ptmkit_warnings Eigen3::Eigen JPEG::JPEG)
