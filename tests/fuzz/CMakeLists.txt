# The on-demand libFuzzer harness (clang only): see fuzz_inputs.cpp.
add_executable(cgdem_fuzz_inputs fuzz_inputs.cpp)
target_compile_options(cgdem_fuzz_inputs PRIVATE -fsanitize=fuzzer,address)
target_link_options(cgdem_fuzz_inputs PRIVATE -fsanitize=fuzzer,address)
target_link_libraries(cgdem_fuzz_inputs PRIVATE cgdem_core)
