cmake_minimum_required(VERSION 3.18)
project(lamina LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
pkg_check_modules(HDF5MPI REQUIRED IMPORTED_TARGET hdf5-openmpi)

# The library: everything but main, so unit tests link the same code the app runs.
file(GLOB_RECURSE LAMINA_SOURCES CONFIGURE_DEPENDS
  src/base/*.cpp src/mesh/*.cpp src/rheology/*.cpp src/material/*.cpp src/particles/*.cpp src/stokes/*.cpp
  src/io/*.cpp src/scenes/*.cpp src/simulation/*.cpp)
add_library(lamina_lib STATIC ${LAMINA_SOURCES})
target_include_directories(lamina_lib PUBLIC include)
target_link_libraries(lamina_lib PUBLIC PkgConfig::PETSC PkgConfig::HDF5MPI MPI::MPI_CXX m)

add_executable(lamina src/apps/lamina.cpp)
# Scenes register themselves from static initialisers: keep every object of the archive.
target_link_libraries(lamina PRIVATE -Wl,--whole-archive lamina_lib -Wl,--no-whole-archive
  PkgConfig::PETSC PkgConfig::HDF5MPI MPI::MPI_CXX m)

enable_testing()
add_subdirectory(tests)

# Benchmark reference program (scripts/bench/solcx_vs_ex43.py); not installed, not part of lamina.
add_executable(lamina_bench_vector_laplacian src/apps/bench_vector_laplacian.cpp)
target_link_libraries(lamina_bench_vector_laplacian PRIVATE PkgConfig::PETSC MPI::MPI_CXX)
