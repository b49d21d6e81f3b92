# Test data rendered at test time (deterministic: fixed seeds). Each clip is a CTest fixture;
# tests that need it list it in sagitta_add_test(... FIXTURES <name>).
#   synth_default: the bundled sample clip (about 4 s, 1280x720, 25 fps) with its truth, in
#                  ${PROJECT_BINARY_DIR}/testdata/synth_default/
if(SAGITTA_BUILD_TESTS)
  add_test(NAME testdata/synth_default
    COMMAND sagitta synth --out ${PROJECT_BINARY_DIR}/testdata/synth_default)
  set_tests_properties(testdata/synth_default PROPERTIES FIXTURES_SETUP synth_default TIMEOUT 120)
endif()
