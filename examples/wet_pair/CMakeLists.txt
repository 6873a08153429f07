# A program of your own against an installed Agglo:
#   cmake -S examples/wet_pair -B build/wet_pair -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build/wet_pair
cmake_minimum_required(VERSION 3.25)
project(agglo_wet_pair LANGUAGES C CXX)  # C: VTK's package looks for MPI's C compiler where MPI is installed

find_package(Agglo 0.2 REQUIRED)

add_executable(wet_pair main.cpp)
target_compile_features(wet_pair PRIVATE cxx_std_20)
target_link_libraries(wet_pair PRIVATE Agglo::core)
