add_library(agglo_app_common STATIC common/cli.cpp common/folder_lock.cpp common/gnuplot.cpp
            common/progress.cpp common/run_files.cpp common/spawn.cpp)
target_include_directories(agglo_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(agglo_app_common PUBLIC agglo_core CLI11::CLI11)

# One executable per folder holding a main.cpp; each is a thin recipe over agglo_core. The other
# sources of a folder are a library of their own, agglo_<folder> (agglo_study: the study's grid,
# runner, tables, trends, report), which the unit tests link too.
file(GLOB AGGLO_APP_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${AGGLO_APP_DIRS})
  if(EXISTS ${dir}/main.cpp)
    get_filename_component(name ${dir} NAME)
    file(GLOB app_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    list(REMOVE_ITEM app_sources ${dir}/main.cpp)
    add_executable(agglo-${name} ${dir}/main.cpp)
    if(app_sources)
      add_library(agglo_${name} STATIC ${app_sources})
      target_include_directories(agglo_${name} PUBLIC ${dir})
      target_link_libraries(agglo_${name} PUBLIC agglo_app_common)
      target_link_libraries(agglo-${name} PRIVATE agglo_${name})
      set_property(GLOBAL APPEND PROPERTY AGGLO_APP_LIBRARIES agglo_${name})
    endif()
    target_link_libraries(agglo-${name} PRIVATE agglo_app_common)
    set_property(GLOBAL APPEND PROPERTY AGGLO_APPS agglo-${name})
  endif()
endforeach()

# agglo-render draws with VTK; vtk_module_autoinit registers the OpenGL and FreeType back ends
# behind VTK's abstract render window and text classes.
if(TARGET agglo-render)
  set(AGGLO_RENDER_VTK VTK::CommonCore VTK::CommonDataModel VTK::CommonMisc VTK::IOXML VTK::IOImage
      VTK::FiltersCore VTK::FiltersSources VTK::RenderingCore VTK::RenderingOpenGL2
      VTK::RenderingFreeType VTK::RenderingAnnotation)
  target_link_libraries(agglo_render PUBLIC ${AGGLO_RENDER_VTK})
  target_link_libraries(agglo-render PRIVATE ${AGGLO_RENDER_VTK})
  vtk_module_autoinit(TARGETS agglo-render agglo_render MODULES ${AGGLO_RENDER_VTK})
endif()

# agglo-bonds reads its frame as agglo-render does.
if(TARGET agglo-bonds)
  target_link_libraries(agglo-bonds PRIVATE agglo_render)
endif()
