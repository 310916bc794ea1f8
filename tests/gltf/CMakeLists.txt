# SPDX-License-Identifier: Apache-2.0
# glTF checks of `ptmkit material` (run_gltf_tests.sh): the Khronos glTF-Validator (label cli),
# and three.js in headless Chromium with screenshots checked against the maps (labels browser, long).
if(NOT TARGET ptmkit)
  return()
endif()
add_test(NAME gltf.validator
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_gltf_tests.sh validate $<TARGET_FILE:ptmkit> ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME gltf.three_chromium
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_gltf_tests.sh three $<TARGET_FILE:ptmkit> ${CMAKE_CURRENT_BINARY_DIR}/work3)
set_tests_properties(gltf.validator PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 600 ENVIRONMENT "${PTMKIT_TEST_ENV}")
set_tests_properties(gltf.three_chromium PROPERTIES LABELS "browser;long" SKIP_RETURN_CODE 77 TIMEOUT 900
                     ENVIRONMENT "${PTMKIT_TEST_ENV}")
