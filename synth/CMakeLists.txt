sagitta_add_library(synth SOURCES synth_placeholder.cpp DEPS sagitta_core)
