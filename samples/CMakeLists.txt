# SPDX-License-Identifier: Apache-2.0
# Small programs showing the core API (the OpenCV module has its own samples in opencv_module/ptm/samples).
foreach(sample relight_ptm synthesize_ptm)
  add_executable(sample_${sample} ${sample}.cpp)
  target_link_libraries(sample_${sample} PRIVATE ptmkit::core ptmkit_warnings)
endforeach()
# Fitting from photos needs ptmkit::photo_io; its test (cli.sample_fit_ptm, tests/cli/) runs it on
# the capture tests/cli's fixtures photograph.
if(TARGET ptmkit::photo_io)
  add_executable(sample_fit_ptm fit_ptm.cpp)
  target_link_libraries(sample_fit_ptm PRIVATE ptmkit::core ptmkit::photo_io ptmkit_warnings)
endif()

if(PTMKIT_BUILD_TESTS)
  # Runs the samples on the real tablet when the shared data is present; skipped (exit 77) otherwise,
  # failed under PTMKIT_REQUIRE_DATA=1 (tests/support/require_data.sh).
  # The folder is chosen when the test runs: $PTMKIT_TEST_DATA, else the configured one.
  set(tablet "\${PTMKIT_TEST_DATA:-${PTMKIT_TEST_DATA_DIR}}/ptm/tablet1.ptm")
  set(require_data ${PROJECT_SOURCE_DIR}/tests/support/require_data.sh)
  add_test(NAME sample_relight_ptm COMMAND sh -c "exec \"$0\" \"${tablet}\" \"$1\" \"${tablet}\" -0.5 0.5 0.7 \"$2\""
           ${require_data} $<TARGET_FILE:sample_relight_ptm> ${CMAKE_CURRENT_BINARY_DIR}/relit.ppm)
  add_test(NAME sample_synthesize_ptm COMMAND sh -c "exec \"$0\" \"${tablet}\" \"$1\" \"${tablet}\" 320 320 \"$2\" 3"
           ${require_data} $<TARGET_FILE:sample_synthesize_ptm> ${CMAKE_CURRENT_BINARY_DIR}/synth.ptm)
  set_tests_properties(sample_relight_ptm sample_synthesize_ptm PROPERTIES LABELS samples SKIP_RETURN_CODE 77)
endif()
