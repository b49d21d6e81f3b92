# The top library layer: the whole chain (`sagitta run`) and its report.
sagitta_add_library(pipeline
  SOURCES pipeline.cpp report.cpp plot.cpp
  DEPS sagitta_dynamics sagitta_kinematics sagitta_tracker sagitta_calibration sagitta_synth
       sagitta_core ${OpenCV_LIBS})

sagitta_add_test(pipeline plot SOURCES plot_test.cpp DEPS sagitta_pipeline)
sagitta_add_test(pipeline sample SOURCES pipeline_test.cpp DEPS sagitta_pipeline)
