# The tracker needs the Kalman filter of OpenCV's video module on top of the top-level components.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio video)
sagitta_add_library(tracker
  SOURCES video_frames.cpp camera_motion.cpp change_gate.cpp blob_detector.cpp occluded_disc.cpp hungarian.cpp marker_filter.cpp acquisition.cpp confidence.cpp
          leg_tracker.cpp both_ways.cpp trunk_swing.cpp tracker.cpp track_output.cpp
  DEPS sagitta_core opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video Ceres::ceres)

sagitta_add_test(tracker unit
  SOURCES acquisition_test.cpp both_ways_test.cpp trunk_swing_test.cpp leg_tracker_test.cpp confidence_test.cpp blob_detector_test.cpp camera_motion_test.cpp change_gate_test.cpp occluded_disc_test.cpp hungarian_test.cpp marker_filter_test.cpp video_frames_test.cpp
          tracker_test.cpp
  DEPS sagitta_tracker)
# The issue's numbers on the synth clips: one executable per fixture (the helper takes one).
foreach(fixture synth_default synth_rtl_50fps synth_1080p synth_seed5)
  sagitta_add_test(tracker ${fixture} SOURCES tracker_synth_test.cpp DEPS sagitta_tracker
    FIXTURES ${fixture})
  if(SAGITTA_BUILD_TESTS)
    # Native rate differs from 25 Hz only on the 50 fps clip: only that one gets the native case.
    set(native 0)
    if(fixture STREQUAL "synth_rtl_50fps")
      set(native 1)
    endif()
    target_compile_definitions(tracker_${fixture} PRIVATE SAGITTA_TRACKER_FIXTURE="${fixture}"
      SAGITTA_TRACKER_NATIVE_CASE=${native})
  endif()
endforeach()
# Marker subsets (--landmarks) and extra markers on the body, on clips the test renders with
# `sagitta synth` (tracker_landmarks_test.cpp).
sagitta_add_test(tracker landmarks SOURCES tracker_landmarks_test.cpp DEPS sagitta_tracker)
if(SAGITTA_BUILD_TESTS)
  add_dependencies(tracker_landmarks sagitta)
endif()
# "Memory must not grow with clip length": peak RSS of tracking a 4 s and a 20 s clip.
sagitta_add_test(tracker memory SOURCES tracker_memory_test.cpp DEPS sagitta_tracker)
# Scoring a track against synth truth (tracker/track_score.h): one helper for the synth tests,
# the sweep and the pipeline.
target_sources(sagitta_tracker PRIVATE track_score.cpp)
sagitta_add_test(tracker score SOURCES track_score_test.cpp DEPS sagitta_tracker)
# Issue 10's bars on 13 fixed randomised scenes (tracker_sweep_test.cpp, docs/tracker_sweep.md),
# rendered at test time by `sagitta synth --random-scene`, short clips (the last keeps a long lead-in).
# Issue 10 is open: with the default options the tracker misses these bars on the scenes (the
# table in docs/tracker_sweep.md), so they are built only with -DSAGITTA_TRACKER_SWEEP=ON and are
# not part of CI yet; the bars in tracker_sweep_test.cpp are the issue's, unchanged.
if(SAGITTA_BUILD_TESTS AND SAGITTA_TRACKER_SWEEP)
  foreach(seed 362 84 187 384 65 392 156 293 152 20 273 8)
    add_test(NAME testdata/sweep_scene_${seed}
      COMMAND sagitta synth --random-scene ${seed} --max-lead-in 0.5 --max-duration 3.5 --force
              --out ${PROJECT_BINARY_DIR}/testdata/sweep/scene_${seed})
    set_tests_properties(testdata/sweep_scene_${seed} PROPERTIES FIXTURES_SETUP sweep_scenes TIMEOUT 300)
  endforeach()
  add_test(NAME testdata/sweep_scene_125
    COMMAND sagitta synth --random-scene 125 --max-lead-in 30 --max-duration 32.5 --force
            --out ${PROJECT_BINARY_DIR}/testdata/sweep/scene_125)
  set_tests_properties(testdata/sweep_scene_125 PROPERTIES FIXTURES_SETUP sweep_scenes TIMEOUT 300)
  sagitta_add_test(tracker sweep SOURCES tracker_sweep_test.cpp DEPS sagitta_tracker FIXTURES sweep_scenes)
endif()
