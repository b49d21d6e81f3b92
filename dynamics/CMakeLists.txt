sagitta_add_library(dynamics
  SOURCES newton_euler.cpp
  DEPS sagitta_kinematics sagitta_core Eigen3::Eigen)

sagitta_add_test(dynamics tests
  SOURCES newton_euler_test.cpp
  DEPS sagitta_dynamics)
