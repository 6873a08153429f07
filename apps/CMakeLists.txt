add_library(agglo_app_common STATIC common/cli.cpp common/progress.cpp)
target_include_directories(agglo_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(agglo_app_common PUBLIC agglo_core CLI11::CLI11)

# One executable per folder holding a main.cpp; each is a thin recipe over agglo_core.
file(GLOB AGGLO_APP_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${AGGLO_APP_DIRS})
  if(EXISTS ${dir}/main.cpp)
    get_filename_component(name ${dir} NAME)
    file(GLOB app_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    add_executable(agglo-${name} ${app_sources})
    target_link_libraries(agglo-${name} PRIVATE agglo_app_common)
  endif()
endforeach()
