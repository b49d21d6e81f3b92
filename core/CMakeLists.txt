sagitta_add_library(core
  SOURCES error.cpp output_dir.cpp process_memory.cpp record_checks.cpp body_checks.cpp landmarks.cpp time_series.cpp csv.cpp io.cpp landmark_table.cpp subject.cpp
          video_encoder.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp)

sagitta_add_test(core tests
  SOURCES csv_test.cpp io_test.cpp output_dir_test.cpp error_test.cpp record_checks_test.cpp body_checks_test.cpp csv_memory_test.cpp landmark_table_test.cpp subject_test.cpp finite_runs_test.cpp time_series_test.cpp process_memory_test.cpp
  DEPS sagitta_core)

# The video encoder's round trip decodes with OpenCV (the library itself only pipes bytes).
sagitta_add_test(core video_encoder
  SOURCES video_encoder_test.cpp
  DEPS sagitta_core ${OpenCV_LIBS})
