add_executable(sagitta
  main.cpp synth_command.cpp calibrate_command.cpp track_command.cpp kinematics_command.cpp
  dynamics_command.cpp run_command.cpp)
target_include_directories(sagitta PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(sagitta PRIVATE sagitta_core sagitta_calibration sagitta_synth sagitta_tracker
  sagitta_kinematics sagitta_dynamics CLI11::CLI11)
target_compile_definitions(sagitta PRIVATE SAGITTA_VERSION="${PROJECT_VERSION}")
set_target_properties(sagitta PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# End-to-end tests of the executable (exit codes, messages, outputs).
sagitta_add_test(cli tests SOURCES cli_test.cpp DEPS sagitta_core)
if(SAGITTA_BUILD_TESTS)
  add_dependencies(cli_tests sagitta)
  target_compile_definitions(cli_tests PRIVATE SAGITTA_EXE="$<TARGET_FILE:sagitta>")
endif()
