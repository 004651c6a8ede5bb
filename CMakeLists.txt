cmake_minimum_required(VERSION 3.20)
project(coilspring VERSION 0.1.0 LANGUAGES CXX)

# C++ core, its unit tests and (when built by scikit-build-core or asked for) the Python module.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(COILSPRING_BUILD_TESTS "Build the C++ unit tests (ctest)" ON)
option(COILSPRING_BUILD_PYTHON "Build the pybind11 module coilspring._core" OFF)
option(COILSPRING_BUILD_FUZZERS "Build the libFuzzer targets of cpp/fuzz (clang; scripts/fuzz.sh --libfuzzer)" OFF)
if(SKBUILD)
  # The Python module's build tree is also the one ctest runs in (scripts/setup.sh turns the
  # tests on there, scripts/test.sh builds and runs them): the library is compiled once.
  set(COILSPRING_BUILD_PYTHON ON)
endif()

# x86-64 with or without AVX-512: the solve kernels pick AVX-512, AVX2 or the portable variant at
# run time (cpp/src/linalg/supernodal_solve.hpp). Elsewhere only the portable variant is compiled.
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  message(WARNING "coilspring is tested on x86-64 only; building for ${CMAKE_SYSTEM_PROCESSOR} "
                  "with the portable solve kernels (untested)")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Spectra 1.0 REQUIRED)
find_package(SUNDIALS 6 REQUIRED)
find_package(CHOLMOD REQUIRED)   # cmake/FindCHOLMOD.cmake: SuiteSparse 5 ships no config
find_package(OpenMP)
find_package(BLAS REQUIRED)      # dgemm for the block eigen solver (OpenBLAS at run time, as CHOLMOD's)

include(GNUInstallDirs)

# One source file per job under cpp/src/<subsystem>/ (docs/architecture.md); new files join the
# library automatically.
file(GLOB_RECURSE COILSPRING_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp")
list(FILTER COILSPRING_SOURCES EXCLUDE REGEX "/cpp/src/capi/")   # the C ABI is its own shared library
add_library(coilspring STATIC ${COILSPRING_SOURCES})
add_library(coilspring::coilspring ALIAS coilspring)
target_include_directories(coilspring PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Private headers sit next to their sources and are included as "<subsystem>/<file>.hpp".
target_include_directories(coilspring PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_link_libraries(coilspring PUBLIC Eigen3::Eigen Spectra::Spectra
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
  SUNDIALS::sunmatrixband SUNDIALS::sunlinsolband
  CHOLMOD::CHOLMOD BLAS::BLAS ${CMAKE_DL_LIBS})
if(OpenMP_CXX_FOUND)
  target_link_libraries(coilspring PUBLIC OpenMP::OpenMP_CXX)
endif()
target_compile_options(coilspring PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
# sqrt and friends without errno (the library never reads it): loops over modes with a sqrt
# vectorise, and the results are the same (sqrt is correctly rounded either way).
target_compile_options(coilspring PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)

# The C ABI (cpp/include/coilspring/coilspring.h): a shared library over the static one that
# exports only the cs_* functions (docs/fmu.md).
add_library(coilspring_c SHARED cpp/src/capi/coilspring_c.cpp)
add_library(coilspring::coilspring_c ALIAS coilspring_c)
target_link_libraries(coilspring_c PRIVATE coilspring)
set_target_properties(coilspring_c PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION 1)
target_link_options(coilspring_c PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wl,--exclude-libs,ALL -Wl,--as-needed>)
target_include_directories(coilspring_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

if(COILSPRING_BUILD_TESTS)
  enable_testing()
  add_subdirectory(cpp/tests)
endif()

if(COILSPRING_BUILD_FUZZERS)
  add_subdirectory(cpp/fuzz)
endif()

if(COILSPRING_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  # Debian's pybind11 2.10 silently corrupts numpy-2 arrays: require the PyPI one.
  find_package(pybind11 2.12 CONFIG REQUIRED)
  file(GLOB COILSPRING_BINDINGS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp")
  # NO_EXTRAS: no link-time optimisation of the module. Only the thin binding code would get it
  # (the numerics are in the static library, built without -flto), and it costs link time.
  pybind11_add_module(_core MODULE NO_EXTRAS ${COILSPRING_BINDINGS})
  target_link_libraries(_core PRIVATE coilspring)
  # Component "python": the only one a wheel installs (pyproject.toml, install.components).
  install(TARGETS _core LIBRARY DESTINATION coilspring COMPONENT python)
endif()

# The FMU binary (fmu/): built where fmpy's FMI headers are found.
add_subdirectory(fmu)

# Installable C++ library with a CMake package config: find_package(coilspring). Component
# "development", so that it can be installed from any build tree, the Python module's too.
install(TARGETS coilspring coilspring_c EXPORT coilspringTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY cpp/include/coilspring DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development)
install(FILES cmake/FindCHOLMOD.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coilspring COMPONENT development)
install(EXPORT coilspringTargets NAMESPACE coilspring::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coilspring COMPONENT development)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/coilspringConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/coilspringConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coilspring)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/coilspringConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/coilspringConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/coilspringConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coilspring COMPONENT development)
