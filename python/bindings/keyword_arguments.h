// Python keyword arguments read as the command line's options: `gamma=1e-7` is `--gamma 1e-07`, so
// that a Python call and a `bipedlqr` command take the same names, defaults and checks (cli/).
#pragma once

#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <CLI/CLI.hpp>

namespace bipedlqr::python {

/// Parses `kwargs` into the options of `command` (whose option variables are then set) as the
/// command line would: keyword `a_b` is option `--a-b`; True sets a flag (False leaves it unset); a
/// float is written in the shortest text that reads back as the same double; a list or tuple is
/// repeated for a repeatable option (--fault) and comma-joined otherwise (--schedule, --gammas);
/// None leaves the option at its default. Throws InvalidArgument (Python's ValueError) naming
/// `function` and the keyword: an unknown keyword (listing the known ones), a value of the wrong
/// type, or the option's own refusal.
void parse_keywords(CLI::App& command, const pybind11::kwargs& kwargs, const std::string& function);

/// The keywords `command` accepts, as a docstring's list: "name: help" lines, one per option.
std::string keyword_help(const CLI::App& command);

/// A command's option set for keyword parsing: a bare CLI11 app without --help.
struct OptionSet {
  CLI::App app;
  OptionSet() { app.set_help_flag(); }
};

/// A function's docstring: `head`, how its keywords are `bipedlqr <command>`'s options, and the
/// keywords `options` accepts.
std::string keyword_docstring(const std::string& head, const std::string& command, const CLI::App& options);

/// keyword_docstring for the options `add(app, args)` adds to a fresh option set.
template <class Args, class AddOptions>
std::string help_of(const std::string& head, const std::string& command, AddOptions add) {
  OptionSet o;
  Args a;
  add(o.app, a);
  return keyword_docstring(head, command, o.app);
}

}  // namespace bipedlqr::python
