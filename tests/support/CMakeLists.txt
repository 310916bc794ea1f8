# SPDX-License-Identifier: Apache-2.0
# ptmkit_test_support: the synthetic PTMs and HSH files every test suite and benchmark builds on
# (header ptm_test/synthetic.hpp). Static, linked to the core; not installed.
add_library(ptmkit_test_support STATIC src/synthetic.cpp src/relief.cpp)
target_include_directories(ptmkit_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ptmkit_test_support PUBLIC ptmkit::core PRIVATE ptmkit_warnings Eigen3::Eigen)
