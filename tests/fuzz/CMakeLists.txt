# libFuzzer executables, one per reader of outside input (AGGLO_FUZZ=ON, clang only; preset `fuzz`).
# Run them with tests/fuzz/run, which CI calls with a bounded time per target.
foreach(target config xyzr checkpoint lammps_data pvd)
  add_executable(fuzz-${target} fuzz_main.cpp fuzz_targets.cpp)
  target_compile_definitions(fuzz-${target} PRIVATE AGGLO_FUZZ_TARGET=${target})
  target_link_libraries(fuzz-${target} PRIVATE agglo_core)
  target_link_options(fuzz-${target} PRIVATE -fsanitize=fuzzer)
endforeach()
