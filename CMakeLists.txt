cmake_minimum_required(VERSION 3.25)
# C is enabled only because VTK's package configuration looks for MPI::MPI_C where MPI is installed.
project(Agglo VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AGGLO_NATIVE "Build for this machine's processor (-march=native)" OFF)
option(AGGLO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AGGLO_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(AGGLO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AGGLO_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; nothing else is built)" OFF)
if(AGGLO_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "AGGLO_FUZZ needs clang (libFuzzer): use the `fuzz` preset")
endif()

find_package(OpenMP REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
# The VTK writers need only CommonCore, CommonDataModel, CommonMisc and IOXML (agglo_core links
# just those); agglo-render and the render test add the rendering modules and IOImage. (No
# InteractionStyle: the pictures are off-screen, and on Debian 12 that module drags in VTK::mpi,
# whose MPI::MPI_C target this project never finds.)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel CommonMisc IOXML IOImage
             FiltersCore FiltersSources RenderingCore RenderingOpenGL2 RenderingFreeType
             RenderingAnnotation)

# Flags every Agglo target shares; none changes a result. -fno-math-errno and -fno-trapping-math
# let GCC vectorise the branch-free pair kernel (its sqrt, and the selects of lanes that divide by
# zero: errno and floating-point traps are never read). -ffp-contract=off keeps a * b + c two
# roundings, so a build with FMA (AGGLO_NATIVE) gives the same bits as one without. No
# -ffast-math: it would break bitwise reproducibility.
add_library(agglo_flags INTERFACE)
target_compile_options(agglo_flags INTERFACE -Wall -Wextra -Wpedantic -fno-math-errno
                       -fno-trapping-math -ffp-contract=off $<$<CONFIG:Release>:-O3>)
if(AGGLO_NATIVE)
  # The machine's own vector units (AVX2 or AVX-512 gathers for the pair kernel): faster, same
  # results, but the binaries may not run on an older processor.
  target_compile_options(agglo_flags INTERFACE -march=native)
endif()
if(AGGLO_SANITIZE)
  target_compile_options(agglo_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)
  target_link_options(agglo_flags INTERFACE -fsanitize=address,undefined)
endif()
if(AGGLO_FUZZ)
  # Coverage for libFuzzer in every object; only the fuzz executables link its driver. Any
  # sanitizer report aborts, so the fuzzer keeps the input that caused it.
  target_compile_options(agglo_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  target_link_options(agglo_flags INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(core)
if(AGGLO_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(apps)
include(cmake/install.cmake)

if(AGGLO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(AGGLO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
