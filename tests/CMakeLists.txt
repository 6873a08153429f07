include(GoogleTest)
file(GLOB AGGLO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(agglo-tests ${AGGLO_TEST_SOURCES})
target_link_libraries(agglo-tests PRIVATE agglo_core agglo_app_common GTest::gtest GTest::gtest_main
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
