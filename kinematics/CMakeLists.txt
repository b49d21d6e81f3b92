# Kinematics stage (issue 5): filtering, residual analysis, splines, anthropometry, the kinematics
# pipeline and its files; the biomodel, Ceres consistent fit and the paper's Newton-Raphson
# baseline (written by the consistent-fit helper) are compiled in as their files land.
set(kinematics_sources butterworth.cpp spline.cpp derivatives.cpp anthropometry.cpp kinematics.cpp kinematics_io.cpp
  pixel_input.cpp)
set(kinematics_fit_sources biomodel.cpp consistent_fit.cpp newton_raphson_projection.cpp)
set(kinematics_have_fit 1)
foreach(src ${kinematics_fit_sources})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    list(APPEND kinematics_sources ${src})
  else()
    set(kinematics_have_fit 0)
  endif()
endforeach()
sagitta_add_library(kinematics SOURCES ${kinematics_sources}
  DEPS sagitta_core sagitta_calibration Eigen3::Eigen Ceres::ceres)
target_compile_definitions(sagitta_kinematics PRIVATE SAGITTA_HAVE_CONSISTENT_FIT=${kinematics_have_fit})

sagitta_add_test(kinematics butterworth SOURCES butterworth_test.cpp DEPS sagitta_kinematics)
sagitta_add_test(kinematics spline SOURCES spline_test.cpp DEPS sagitta_kinematics)
sagitta_add_test(kinematics derivatives SOURCES derivatives_test.cpp DEPS sagitta_kinematics)
sagitta_add_test(kinematics winter SOURCES winter_test.cpp DEPS sagitta_kinematics)
sagitta_add_test(kinematics pipeline SOURCES kinematics_test.cpp DEPS sagitta_kinematics)
sagitta_add_test(kinematics synth_truth SOURCES synth_truth_test.cpp DEPS sagitta_kinematics
  FIXTURES synth_default)
foreach(name biomodel consistent_fit newton_raphson_projection)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}_test.cpp)
    sagitta_add_test(kinematics ${name} SOURCES ${name}_test.cpp DEPS sagitta_kinematics)
  endif()
endforeach()
