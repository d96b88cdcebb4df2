# libFuzzer targets (clang only): configure with -DLPM_FUZZ=ON and CC=clang CXX=clang++; see
# scripts/fuzz.sh. The library is built with coverage instrumentation and ASan + UBSan.
foreach(target scene_file scene_set checkpoint)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE lpm_objects)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
