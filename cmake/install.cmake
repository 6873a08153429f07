# `cmake --install BUILD --prefix PREFIX`: the apps into PREFIX/bin, agglo_core and its headers
# into PREFIX/lib and PREFIX/include/agglo, the presets into PREFIX/share/agglo/presets, and a
# CMake package (PREFIX/lib/cmake/Agglo) so that another project builds against the library with
# find_package(Agglo) and target_link_libraries(x Agglo::core). examples/ holds such a project.
include(CMakePackageConfigHelpers)

get_property(agglo_apps GLOBAL PROPERTY AGGLO_APPS)
install(TARGETS ${agglo_apps} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# agglo_flags carries the flags that keep a program's inlined laws on the same bits as Agglo's
# (no FMA contraction, no errno from sqrt): Agglo::core brings them along.
set_target_properties(agglo_core PROPERTIES EXPORT_NAME core)
set_target_properties(agglo_flags PROPERTIES EXPORT_NAME flags)
install(TARGETS agglo_core agglo_flags EXPORT AggloTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/agglo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/presets
        DESTINATION ${CMAKE_INSTALL_DATADIR}/agglo)

set(agglo_package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/Agglo)
install(EXPORT AggloTargets NAMESPACE Agglo:: FILE AggloTargets.cmake
        DESTINATION ${agglo_package_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/AggloConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/AggloConfig.cmake
                              INSTALL_DESTINATION ${agglo_package_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/AggloConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/AggloConfig.cmake ${PROJECT_BINARY_DIR}/AggloConfigVersion.cmake
        DESTINATION ${agglo_package_dir})
