#pragma once
// Shared helpers of the pybind11 module coilspring._core. The bindings are thin: they
// convert types, release the GIL around long calls and forward progress; no physics here.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "coilspring/common/progress.hpp"

namespace py = pybind11;

// One function per area, each in its own bind_*.cpp, called from module.cpp.
void bind_spec(py::module_& m);
void bind_engine(py::module_& m);
void bind_chain(py::module_& m);
void bind_solid(py::module_& m);
void bind_flexible(py::module_& m);
void bind_beam(py::module_& m);
void bind_wave(py::module_& m);
void bind_force_element(py::module_& m);

// Wraps an optional Python callable progress(fraction, stage) for use inside a
// py::gil_scoped_release block. Every call re-acquires the GIL, checks for Ctrl-C
// (which cancels the computation: coilspring::Cancelled -> coilspring.Cancelled, a
// KeyboardInterrupt) and calls the callable. Create it before releasing the GIL and let
// it go out of scope after re-acquiring it; C++ code must not keep a copy.
coilspring::ProgressCallback wrap_progress(const py::object& callback);
