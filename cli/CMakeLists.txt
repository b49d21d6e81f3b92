add_executable(sagitta
  main.cpp synth_command.cpp calibrate_command.cpp calibrate_flags.cpp track_command.cpp kinematics_command.cpp
  dynamics_command.cpp run_command.cpp batch_command.cpp)
target_include_directories(sagitta PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(sagitta PRIVATE sagitta_core sagitta_calibration sagitta_synth sagitta_tracker
  sagitta_kinematics sagitta_dynamics sagitta_pipeline CLI11::CLI11)
target_compile_definitions(sagitta PRIVATE SAGITTA_VERSION="${PROJECT_VERSION}")
set_target_properties(sagitta PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# End-to-end tests of the executable, one file per stage: cli/<stage>_cli_test.cpp
# (exit codes, one-line messages, outputs). They use cli/test_util.h to run the binary.
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_cli_test.cpp)
foreach(src ${cli_tests})
  get_filename_component(stem ${src} NAME_WE)
  sagitta_add_test(cli ${stem} SOURCES ${src} DEPS sagitta_core FIXTURES synth_default)
  if(SAGITTA_BUILD_TESTS)
    add_dependencies(cli_${stem} sagitta)
  endif()
endforeach()

sagitta_add_test(cli progress_printer SOURCES progress_printer_test.cpp DEPS sagitta_core)

# `sagitta run` from calibration images on the sample clip, once, for the tests of its outputs
# (identity with the stage commands, report in a headless browser, OpenSim exports, batches).
if(SAGITTA_BUILD_TESTS)
  add_test(NAME testdata/run_default
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fixture.sh $<TARGET_FILE:sagitta>
            ${PROJECT_BINARY_DIR}/testdata/synth_default ${PROJECT_BINARY_DIR}/testdata/run_default)
  set_tests_properties(testdata/run_default PROPERTIES FIXTURES_SETUP run_default
    FIXTURES_REQUIRED synth_default TIMEOUT 300)
  sagitta_add_test(cli run_output SOURCES run_output_test.cpp DEPS sagitta_pipeline FIXTURES run_default)
  sagitta_add_test(cli batch_run SOURCES batch_run_test.cpp DEPS sagitta_pipeline FIXTURES run_default)
  add_dependencies(cli_run_output sagitta)
  add_dependencies(cli_batch_run sagitta)
  # --landmarks end to end: a four-marker clip tracked, then kinematics with run_default's calibration.
  sagitta_add_test(cli track_landmarks SOURCES track_landmarks_test.cpp DEPS sagitta_core FIXTURES run_default)
  add_dependencies(cli_track_landmarks sagitta)
endif()
# The bad-input corpus of issue 13 (testdata/bad_inputs/): exit codes, one-line messages, nothing
# written, no input modified, every case under a 10 s timeout.
sagitta_add_test(cli bad_input_corpus SOURCES bad_input_corpus_test.cpp DEPS sagitta_core nlohmann_json::nlohmann_json
  FIXTURES synth_default)
if(SAGITTA_BUILD_TESTS)
  add_dependencies(cli_bad_input_corpus sagitta)
endif()
