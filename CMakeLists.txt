cmake_minimum_required(VERSION 3.13.4)

find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)
# Release unless asked otherwise: set before deal.II's macro, which would
# make an unset build type Debug
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release or Debug)" FORCE)
endif()
deal_ii_initialize_cached_variables()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

project(fdem-tm3d LANGUAGES CXX)

find_package(OpenMP REQUIRED COMPONENTS CXX)

# The library: everything but main(), so that tests and the benchmark link the
# same code the program runs.
file(GLOB_RECURSE FDEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/source/*.cc)
list(REMOVE_ITEM FDEM_SOURCES ${CMAKE_SOURCE_DIR}/source/main.cc)
add_library(fdem ${FDEM_SOURCES})
target_include_directories(fdem PUBLIC ${CMAKE_SOURCE_DIR}/include)
deal_ii_setup_target(fdem)
target_link_libraries(fdem OpenMP::OpenMP_CXX)

# Code generation that leaves every result bitwise the same. The math
# functions set no errno (nothing reads it): a square root is then one
# instruction, also on the lanes of base/lanes.h. FDEM_NATIVE (on by default)
# compiles for the instruction set of the machine that builds (AVX2, AVX-512
# where it has them; the time loop's lanes are then as wide as its
# registers), without contracting a*b+c into FMA, whose single rounding would
# change the results: the same results as a portable build (OFF), faster,
# in a binary that runs only on processors with the same instructions
# (fdem-tm3d says so and stops on others).
target_compile_options(fdem PUBLIC -fno-math-errno)
option(FDEM_NATIVE
  "Compile for this machine's instruction set (the same results, a binary for machines like it)"
  ON)
if(FDEM_NATIVE)
  target_compile_options(fdem PUBLIC -march=native -ffp-contract=off)
endif()

add_executable(fdem-tm3d source/main.cc)
deal_ii_setup_target(fdem-tm3d)
target_link_libraries(fdem-tm3d fdem)

enable_testing()
add_subdirectory(tests)
add_subdirectory(benchmarks)
