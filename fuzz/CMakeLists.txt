# libFuzzer targets (clang): cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DPDLEE_FUZZ=ON
# (scripts/fuzz builds and runs them; docs/reliability.md). The library is built with coverage
# instrumentation and AddressSanitizer + UndefinedBehaviorSanitizer (set by the top CMakeLists).
foreach(target units scenario checkpoint)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE pdlee_core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
