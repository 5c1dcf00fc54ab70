#pragma once
// The parts of the Python module, each binding one area of the library.
#include <pybind11/pybind11.h>

namespace ndtslam::python {
void bindMatch(pybind11::module_& m);     // register
void bindPipeline(pybind11::module_& m);  // Odometry, run
void bindEval(pybind11::module_& m);      // evaluate
void bindUrban(pybind11::module_& m);     // urbanization
void bindSim(pybind11::module_& m);       // simulate
}  // namespace ndtslam::python
