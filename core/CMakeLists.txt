file(GLOB_RECURSE AGGLO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(agglo_core STATIC ${AGGLO_CORE_SOURCES})
target_include_directories(agglo_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(agglo_core PUBLIC AGGLO_VERSION="${PROJECT_VERSION}")
target_link_libraries(agglo_core
  PUBLIC agglo_flags OpenMP::OpenMP_CXX Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus VTK::CommonCore VTK::CommonDataModel VTK::CommonMisc VTK::IOXML)

# The pair kernel's vector loop is long enough to run out of registers; GCC's pre-allocation
# scheduling, told to mind register pressure, spills less (15 % faster here; the same bits).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/engine/forces.cpp PROPERTIES COMPILE_OPTIONS "-fschedule-insns;-fsched-pressure")
endif()
