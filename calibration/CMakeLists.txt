sagitta_add_library(calibration
  SOURCES camera_model.cpp board.cpp intrinsics.cpp plane.cpp calibrate.cpp
  DEPS sagitta_core opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d)

sagitta_add_test(calibration camera_model SOURCES camera_model_test.cpp DEPS sagitta_calibration)
sagitta_add_test(calibration intrinsics SOURCES intrinsics_test.cpp DEPS sagitta_calibration)
sagitta_add_test(calibration synth SOURCES calibrate_synth_test.cpp DEPS sagitta_calibration FIXTURES synth_default)
