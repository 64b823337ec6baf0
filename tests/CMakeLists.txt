find_package(GTest REQUIRED)

file(GLOB UNIT_SOURCES CONFIGURE_DEPENDS unit/*.cpp)
add_executable(lamina_unit ${UNIT_SOURCES})
target_link_libraries(lamina_unit PRIVATE -Wl,--whole-archive lamina_lib -Wl,--no-whole-archive
  GTest::gtest GTest::gtest_main PkgConfig::PETSC PkgConfig::HDF5MPI MPI::MPI_CXX m)
include(GoogleTest)
gtest_discover_tests(lamina_unit TEST_PREFIX "unit.")

# MPI verification tests: Python drivers (Debian's /usr/bin/python3 with numpy and h5py) run the
# lamina binary on 1 and 2 ranks and read the JSON summaries and HDF5 files it writes.
set(PY /usr/bin/python3)
set(DRIVER_ENV "LAMINA=$<TARGET_FILE:lamina>;LAMINA_SOURCE=${PROJECT_SOURCE_DIR}")
function(lamina_mpi_test name script)
  add_test(NAME mpi.${name} COMMAND ${PY} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/${script} ${ARGN}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(mpi.${name} PROPERTIES ENVIRONMENT "${DRIVER_ENV}" SKIP_RETURN_CODE 77
                       PROCESSORS 2)
endfunction()
lamina_mpi_test(mms_convergence mms_convergence.py)
lamina_mpi_test(solcx_convergence solcx_convergence.py)
lamina_mpi_test(output_readback output_readback.py)
lamina_mpi_test(bad_input bad_input.py)
lamina_mpi_test(solver_presets solver_presets.py)
lamina_mpi_test(paraview_opens paraview_opens.py)
lamina_mpi_test(solcx_vs_ex43_analytic solcx_vs_ex43_analytic.py)
lamina_mpi_test(memory_clean memory_clean.py)
lamina_mpi_test(rotation_advection rotation_advection.py)
lamina_mpi_test(particle_quadrature particle_quadrature.py)
lamina_mpi_test(rayleigh_taylor rayleigh_taylor.py)
lamina_mpi_test(layered layered.py)
lamina_mpi_test(compressible compressible.py)
lamina_mpi_test(viscoelastic viscoelastic.py)
lamina_mpi_test(cosserat cosserat.py)
lamina_mpi_test(fletcher fletcher.py)
lamina_mpi_test(fold fold.py)
lamina_mpi_test(solver_scaling solver_scaling.py)
lamina_mpi_test(restart restart.py)
