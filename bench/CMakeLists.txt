# The Google Benchmark suite: every bench_*.cpp (other sources here are separate tools).
file(GLOB AGGLO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(AGGLO_BENCH_SOURCES)
  add_executable(agglo-bench ${AGGLO_BENCH_SOURCES})
  target_link_libraries(agglo-bench PRIVATE agglo_core benchmark::benchmark)
  target_compile_definitions(agglo-bench
                             PRIVATE AGGLO_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/data/bench")
endif()

# The Agglo side of bench/compare-lammps: one dry workload prepared as a LAMMPS data file.
add_executable(agglo-workload dry_workload.cpp)
target_link_libraries(agglo-workload PRIVATE agglo_app_common)

if(AGGLO_BUILD_TESTS)
  # Every benchmark case once, with a tiny minimum time, so the suite cannot rot unnoticed.
  if(TARGET agglo-bench)
    add_test(NAME bench_smoke COMMAND agglo-bench --benchmark_min_time=0.0001)
    set_tests_properties(bench_smoke PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=passive")
  endif()
  # The physics agreement of compare-lammps on a 500-particle packing; skipped (code 77, with
  # the reason printed) where LAMMPS is not installed.
  add_test(NAME compare_lammps_check
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare-lammps --check --particles 500 --threads 1
                   --pack-exe $<TARGET_FILE:agglo-pack> --workload-exe $<TARGET_FILE:agglo-workload>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/compare-check)
  set_tests_properties(compare_lammps_check PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                       ENVIRONMENT "OMP_NUM_THREADS=1")
  # Hertz and Mindlin against pair_style granular (docs/model.md#other-laws-beside-the-papers).
  add_test(NAME compare_lammps_check_hertz
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare-lammps --check --model hertz --particles 500
                   --threads 1 --pack-exe $<TARGET_FILE:agglo-pack>
                   --workload-exe $<TARGET_FILE:agglo-workload>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/compare-check-hertz)
  set_tests_properties(compare_lammps_check_hertz PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                       ENVIRONMENT "OMP_NUM_THREADS=1")
  # The portable kernels against the AVX-512 ones, bit for bit (valgrind hides AVX-512); skipped
  # (code 77) without valgrind or without AVX-512.
  add_test(NAME portable_path_same_bits
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/portable-bits --pack-exe $<TARGET_FILE:agglo-pack>
                   --workload-exe $<TARGET_FILE:agglo-workload>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/portable-bits)
  set_tests_properties(portable_path_same_bits PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
