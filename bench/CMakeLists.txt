# Benchmarks (Google Benchmark), off by default: -DSAGITTA_BUILD_BENCH=ON.
# One executable per file bench/<name>_bench.cpp, linked against all libraries.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE sagitta_core sagitta_calibration sagitta_synth
    sagitta_tracker sagitta_kinematics sagitta_dynamics benchmark::benchmark)
  target_compile_definitions(${stem} PRIVATE SAGITTA_TESTDATA_DIR="${SAGITTA_TESTDATA_DIR}"
    SAGITTA_EXE="${PROJECT_BINARY_DIR}/bin/sagitta")
  set_target_properties(${stem} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
# The filming-conditions sweep harness (docs/tracker_sweep.md): a plain program, not a benchmark.
add_executable(tracker_sweep_run tracker_sweep.cpp)
target_link_libraries(tracker_sweep_run PRIVATE sagitta_tracker)
target_compile_definitions(tracker_sweep_run PRIVATE SAGITTA_EXE="${PROJECT_BINARY_DIR}/bin/sagitta")
set_target_properties(tracker_sweep_run PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
# Issue 12 item 4: no fit / rigid fit / artefact-weighted fit against the bone truth on realistic-
# artefact synth clips tracked from video (docs/kinematics.md "Defaults chosen on truth").
add_executable(skin_artefact_compare_run skin_artefact_compare.cpp)
target_link_libraries(skin_artefact_compare_run PRIVATE sagitta_pipeline)
set_target_properties(skin_artefact_compare_run PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
# Why a sweep scene is not labelled: the true markers' blobs and the body rule that rejects them.
add_executable(label_diagnose label_diagnose.cpp)
target_link_libraries(label_diagnose PRIVATE sagitta_tracker)
set_target_properties(label_diagnose PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
# Calibration of the tracker's confidence on tracked sweep scenes (docs/tracker_sweep.md).
add_executable(confidence_calibration confidence_calibration.cpp)
target_link_libraries(confidence_calibration PRIVATE sagitta_tracker)
set_target_properties(confidence_calibration PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
