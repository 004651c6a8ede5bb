# libFuzzer targets of the C++ entry points that take raw data (docs/reliability.md,
# "libFuzzer targets"). Built only with -DCOILSPRING_BUILD_FUZZERS=ON and a compiler that has
# -fsanitize=fuzzer (clang); scripts/fuzz.sh --libfuzzer SECONDS configures build/fuzz with
# clang, builds them and runs each. Each target compiles only the library sources it needs,
# with AddressSanitizer and UndefinedBehaviorSanitizer.
#
# Two ways in: from the root CMakeLists.txt with -DCOILSPRING_BUILD_FUZZERS=ON (the whole
# project's dependencies must then be found with clang, OpenMP included: libomp-dev), or on its
# own, `cmake -S cpp/fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++` (what scripts/fuzz.sh
# does), which needs Eigen only.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.20)
  project(coilspring_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  get_filename_component(COILSPRING_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
else()
  set(COILSPRING_ROOT ${COILSPRING_ROOT})
endif()
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
check_cxx_source_compiles("
#include <cstdint>
#include <cstddef>
extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }" COILSPRING_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
if(NOT COILSPRING_HAVE_LIBFUZZER)
  message(WARNING "COILSPRING_BUILD_FUZZERS: ${CMAKE_CXX_COMPILER_ID} has no libFuzzer (-fsanitize=fuzzer); "
                  "configure with CMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh --libfuzzer does). No fuzz targets.")
  return()
endif()

set(SRC ${COILSPRING_ROOT}/cpp/src)
function(coilspring_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${COILSPRING_ROOT}/cpp/include ${SRC} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE Eigen3::Eigen)
  target_compile_options(${name} PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

coilspring_fuzzer(fuzz_spring_spec ${SRC}/spring/spring_spec.cpp ${SRC}/spring/centerline.cpp ${SRC}/common/errors.cpp)
coilspring_fuzzer(fuzz_reduced_model ${SRC}/io/reduced_model_file.cpp ${SRC}/dynamics/partitioned_system.cpp
  ${SRC}/common/errors.cpp)
coilspring_fuzzer(fuzz_mesh_options ${SRC}/models/solid/solid_mesh.cpp ${SRC}/models/solid/tet10.cpp
  ${SRC}/spring/spring_spec.cpp ${SRC}/spring/centerline.cpp ${SRC}/common/errors.cpp ${SRC}/common/memory.cpp)
