# Catch2 (v2, Debian) unit tests; every .cpp here and in the subsystem folders (mirroring
# cpp/src's first level) joins one executable.
find_package(Catch2 REQUIRED)
file(GLOB_RECURSE COILSPRING_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
# In the Python module's build tree the tests are built on request only (scripts/test.sh), so
# that `pip install` does not compile them.
if(SKBUILD)
  set(COILSPRING_TESTS_EXCLUDE EXCLUDE_FROM_ALL)
endif()
add_executable(coilspring_tests ${COILSPRING_TESTS_EXCLUDE} ${COILSPRING_TEST_SOURCES})
# Tests include test helpers as "<folder>/<file>.hpp" and, where they test internals, the
# library's private headers the same way.
target_include_directories(coilspring_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/cpp/src)
target_link_libraries(coilspring_tests PRIVATE coilspring Catch2::Catch2)
# Catch2's single header and Eigen parsed once for all test files: the test build takes 1.8
# instead of 2.4 minutes on two cores (a tenth of CI). test_main.cpp defines CATCH_CONFIG_MAIN
# before its own include (Catch2's implementation), so it does without.
target_precompile_headers(coilspring_tests PRIVATE <catch2/catch.hpp> <Eigen/Dense> <Eigen/Sparse> <cmath> <vector>)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
include(Catch)
# One malloc arena (read by glibc at start-up, before any thread): the [memory] tests cap the
# address space and check limits at its boundary, and a BLAS or OpenMP pool thread that
# allocated for the first time would otherwise reserve a new 64 MiB arena at any moment.
catch_discover_tests(coilspring_tests PROPERTIES ENVIRONMENT "MALLOC_ARENA_MAX=1")

# The solver tests once more with the portable solve kernels forced (COILSPRING_KERNELS,
# cpp/src/linalg/supernodal_solve.hpp), so that both kernel paths run on every machine; the
# dynamics tests too, whose small matrix-vector products follow the same choice (small_gemv.hpp),
# and the force element's free steps (their bound's loop has both variants).
add_test(NAME solver_tests_with_portable_kernels
  COMMAND coilspring_tests "[sparse],[block-lanczos],[solid],[flexible],[craig-bampton],[modal-stress],[dynamics],[exact],[free-steps]")
set_tests_properties(solver_tests_with_portable_kernels PROPERTIES ENVIRONMENT COILSPRING_KERNELS=portable)

add_test(NAME solver_tests_print_no_cholmod_warnings
  COMMAND ${CMAKE_COMMAND} -DTEST_EXE=$<TARGET_FILE:coilspring_tests> -P ${CMAKE_CURRENT_SOURCE_DIR}/quiet_solvers_test.cmake)

# The installed library must be usable by another CMake project (examples/cpp_consumer).
add_test(NAME cpp_consumer_builds_against_install
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_SOURCE_DIR}/examples/cpp_consumer
    -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer-test
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)

# The C ABI from a C program (cpp/tests/capi): a chain with contact and a flexible element
# through a sweep, against Python's simulate() on the same sampled input. The reference comes
# from the project's Python (.venv) in a fixture; without it the test is skipped.
enable_language(C)
add_executable(capi_sweep_test capi/test_capi_sweep.c)
target_link_libraries(capi_sweep_test PRIVATE coilspring_c m)
find_program(COILSPRING_TEST_PYTHON NAMES python PATHS ${PROJECT_SOURCE_DIR}/.venv/bin NO_DEFAULT_PATH)
if(COILSPRING_TEST_PYTHON)
  set(CAPI_DIR ${CMAKE_BINARY_DIR}/capi-reference)
  add_test(NAME capi_reference COMMAND ${COILSPRING_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/capi/make_reference.py ${CAPI_DIR})
  set_tests_properties(capi_reference PROPERTIES FIXTURES_SETUP capi_ref SKIP_RETURN_CODE 77)
  add_test(NAME capi_sweep COMMAND capi_sweep_test ${CAPI_DIR})
  set_tests_properties(capi_sweep PROPERTIES FIXTURES_REQUIRED capi_ref)
endif()
