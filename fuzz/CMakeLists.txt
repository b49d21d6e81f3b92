# libFuzzer targets (clang only): -DCMAKE_CXX_COMPILER=clang++ -DSAGITTA_FUZZ=ON
add_executable(csv_fuzz csv_fuzz.cpp)
target_compile_options(csv_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(csv_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(csv_fuzz PRIVATE sagitta_core)
