// Each file registers one area of the core with the module.
#pragma once

#include <pybind11/pybind11.h>

namespace spinflight::python {
void register_scenario(pybind11::module_& m);
void register_flight(pybind11::module_& m);
void register_batch(pybind11::module_& m);
}  // namespace spinflight::python
