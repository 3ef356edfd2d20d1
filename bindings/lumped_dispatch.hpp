#pragma once
// simulate_impact (bindings/impact_py.cpp) hands cases with model.car = "lumped" to the lumped
// bindings (bindings/lumped_py.cpp).
#include <pybind11/pybind11.h>

#include "underride/lumped/lumped_impact.hpp"

namespace underride::py {
/// True when the Python case (path, preset, dict) with its overrides is a lumped-car case.
bool IsLumpedPyCase(const pybind11::object& case_obj, const pybind11::object& overrides);
/// Its values (and the schema they refer to) from a path, preset or dict, then the overrides.
lumped::LumpedCaseValues ResolveLumpedPyCase(const pybind11::object& case_obj, const pybind11::object& overrides);
/// Runs it; returns the simulate_impact dict (summary, history, events, case_toml, name, speed).
pybind11::dict SimulateLumpedPy(const pybind11::object& case_obj, const pybind11::object& overrides);
}  // namespace underride::py
