#pragma once
/// \file
/// The constructor's arguments of sphns.NeighbourSearch and sphns.PointSets: one table
/// (keywords.cpp: name, default, type, description of each) from which both classes' __init__,
/// its argument parsing, the options part of their docstrings and the module attribute
/// sphns._sphns.OPTIONS are made. tests/python/test_stubs.py checks the stubs
/// (python/sphns/_sphns.pyi) against OPTIONS and __init__. A new option is one row there.

#include <pybind11/pybind11.h>

#include <string>

namespace sphns::python {

namespace py = pybind11;

/// Defines __init__(radius, *, method=..., ...) from the table: pybind11 converts each argument
/// to its row's C++ type (a TypeError naming the signature otherwise), the rows' setters store
/// them in a SearchOptions in table order, and Object's constructor validates it. Defined for
/// SearchObject and PointSetsObject.
template <class Object>
void def_init(py::class_<Object>& c);

/// A class docstring: `intro`, the constructor's signature "name(radius, *, ...)", the
/// Parameters section (one entry per row) and `body`, separated by blank lines.
std::string class_doc(const char* name, const char* intro, const char* body);

/// The table for Python (the module attribute OPTIONS): a tuple of (name, default, annotation,
/// description), default being the Python literal as text, or None for the required radius.
py::tuple option_table();

/// The search's option table (sphns/search/options.hpp) for Python (the module attribute
/// SEARCH_OPTIONS): a tuple of (name, flag, fronts, accepted, help), fronts being the names of
/// the front ends that offer the option ("config", "cli", "python").
py::tuple search_option_table();

}  // namespace sphns::python
