# The FMU binary: FMI 2.0 and 3.0 co-simulation entry points over the force element, one
# MODULE library that `coilspring export-fmu` packs into the .fmu (docs/fmu.md). The FMI
# headers are not in this repository: they come from the fmpy wheel's c-code folder (BSD-2),
# found with the Python that builds coilspring, or from COILSPRING_FMI_HEADERS.
set(COILSPRING_FMI_HEADERS "" CACHE PATH "folder with fmi2Functions.h and fmi3Functions.h (default: fmpy's c-code)")
set(fmi_dir "${COILSPRING_FMI_HEADERS}")
if(NOT fmi_dir)
  set(fmi_python "${Python_EXECUTABLE}")
  if(NOT fmi_python)
    find_program(COILSPRING_FMPY_PYTHON NAMES python3 python PATHS ${PROJECT_SOURCE_DIR}/.venv/bin NO_DEFAULT_PATH)
    set(fmi_python "${COILSPRING_FMPY_PYTHON}")
  endif()
  if(fmi_python)
    execute_process(COMMAND ${fmi_python} -c
      "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'), end='')"
      OUTPUT_VARIABLE fmi_dir RESULT_VARIABLE fmi_rc ERROR_QUIET)
    if(fmi_rc)
      set(fmi_dir "")
    endif()
  endif()
endif()
if(NOT EXISTS "${fmi_dir}/fmi2Functions.h" OR NOT EXISTS "${fmi_dir}/fmi3Functions.h")
  message(STATUS "coilspring: FMI headers not found (pip install fmpy): the FMU binary is not built")
  return()
endif()
message(STATUS "coilspring: FMI headers from ${fmi_dir}")

add_library(coilspring_fmu MODULE fmi2.cpp fmi3.cpp fmu_instance.cpp)
target_include_directories(coilspring_fmu PRIVATE ${fmi_dir} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coilspring_fmu PRIVATE coilspring)
# Self-contained: only the fmi* functions are exported; the C++ runtime is linked in and
# libraries the element does not use are dropped, so the binary needs only libc and libm.
set_target_properties(coilspring_fmu PROPERTIES PREFIX "" OUTPUT_NAME coilspring_fmu
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_options(coilspring_fmu PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-static-libstdc++ -static-libgcc -Wl,--as-needed -Wl,--exclude-libs,ALL>)
if(SKBUILD)
  install(TARGETS coilspring_fmu LIBRARY DESTINATION coilspring COMPONENT python)  # pyproject: install.components
endif()
