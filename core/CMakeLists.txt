file(GLOB_RECURSE AGGLO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# agglo::commit() is generated at every build (cmake/commit.cmake), so `--version` and run.json
# name the commit the binaries were built from, not the one CMake last configured.
set(AGGLO_COMMIT_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/commit.cpp)
add_custom_target(agglo_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${AGGLO_COMMIT_SOURCE}
          -P ${PROJECT_SOURCE_DIR}/cmake/commit.cmake
  BYPRODUCTS ${AGGLO_COMMIT_SOURCE}
  COMMENT "Reading the source tree's commit" VERBATIM)
add_library(agglo_core STATIC ${AGGLO_CORE_SOURCES} ${AGGLO_COMMIT_SOURCE})
add_library(Agglo::core ALIAS agglo_core)
add_dependencies(agglo_core agglo_commit)
target_include_directories(agglo_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(agglo_core PRIVATE AGGLO_VERSION="${PROJECT_VERSION}")
target_link_libraries(agglo_core
  PUBLIC agglo_flags OpenMP::OpenMP_CXX Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus VTK::CommonCore VTK::CommonDataModel VTK::CommonMisc VTK::IOXML)

# The pair kernel's vector loop is long enough to run out of registers; GCC's pre-allocation
# scheduling, told to mind register pressure, spills less (15 % faster here; the same bits).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/engine/forces.cpp PROPERTIES COMPILE_OPTIONS "-fschedule-insns;-fsched-pressure")
endif()
