include(GoogleTest)
file(GLOB AGGLO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(agglo-tests ${AGGLO_TEST_SOURCES})
target_link_libraries(agglo-tests PRIVATE agglo_core agglo_app_common agglo_study GTest::gtest GTest::gtest_main
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOImage)
# App-level tests run the apps: build them with the tests.
get_property(AGGLO_APPS GLOBAL PROPERTY AGGLO_APPS)
add_dependencies(agglo-tests ${AGGLO_APPS})
target_compile_definitions(agglo-tests PRIVATE
  AGGLO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AGGLO_APP_DIR="${PROJECT_BINARY_DIR}/apps")
# One OpenMP thread per test process, so `ctest -j` does not oversubscribe the cores; the
# determinism tests set their own thread counts.
gtest_discover_tests(agglo-tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=1")

# The fuzz targets' entry points, so the regression test replays their corpora in every build.
target_sources(agglo-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_targets.cpp)
target_include_directories(agglo-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)

# Under the sanitizers every test runs several times slower: the packing tests (2000 spheres packed
# from scratch) outgrow the 600 s above. A longer limit there, set after discovery on the list of
# discovered tests, so that no test is dropped or shrunk below what it checks. The render tests
# draw through Mesa's OpenGL driver, which leaks a little at exit from a library it has already
# unloaded (no Agglo frame in the report, nothing to suppress by name): leak checking is off for
# them alone, address and undefined-behaviour checking stay on.
if(AGGLO_SANITIZE)
  set(AGGLO_SANITIZER_TESTS_FILE ${CMAKE_CURRENT_BINARY_DIR}/sanitizer_tests.cmake)
  file(WRITE ${AGGLO_SANITIZER_TESTS_FILE}
       "if(DEFINED agglo-tests_TESTS)\n"
       "  set_tests_properties(\${agglo-tests_TESTS} PROPERTIES TIMEOUT 1800)\n"
       "  foreach(t IN LISTS agglo-tests_TESTS)\n"
       "    if(t MATCHES \"^Render\\\\.\")\n"
       "      set_tests_properties(\${t} PROPERTIES ENVIRONMENT_MODIFICATION\n"
       "                           \"ASAN_OPTIONS=set:detect_leaks=0\")\n"
       "    endif()\n"
       "  endforeach()\n"
       "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${AGGLO_SANITIZER_TESTS_FILE})
endif()
