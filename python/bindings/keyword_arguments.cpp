#include "python/bindings/keyword_arguments.h"

#include <pybind11/numpy.h>

#include <algorithm>

#include "cli/cli_common.h"
#include "runtime/common/error.h"

namespace py = pybind11;

namespace bipedlqr::python {

namespace {

std::string option_name(std::string keyword) {
  std::replace(keyword.begin(), keyword.end(), '_', '-');
  return "--" + keyword;
}

std::string keyword_name(const CLI::Option& option) {
  std::string name = option.get_name(false, true);  // "--a-b"
  name.erase(0, name.find_first_not_of('-'));
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

const std::string kKeywordNote =
    "\n\nKeywords are the command line's options (`bipedlqr {command} --help`): keyword a_b is option --a-b, "
    "with the same defaults and checks; a float is passed exactly, a list as the option's comma-separated or "
    "repeated values, True sets a flag. ValueError names a keyword that is wrong; bipedlqr.NoSolution says "
    "why a design has no stabilizing solution.\n\nKeywords:\n";

std::string known_keywords(const CLI::App& command) {
  std::string list;
  for (const CLI::Option* o : command.get_options())
    if (!o->get_lnames().empty()) list += (list.empty() ? "" : ", ") + keyword_name(*o);
  return list;
}

// Python's bool and NumPy's (what a comparison in a notebook gives).
bool is_bool(const py::handle& value) {
  if (py::isinstance<py::bool_>(value)) return true;
  const py::handle type = py::type::handle_of(value);
  return py::str(type.attr("__module__")).cast<std::string>() == "numpy" &&
         py::str(type.attr("__name__")).cast<std::string>() == "bool_";
}

// A NumPy array of one or more dimensions (a 0-d array is a scalar).
bool is_array(const py::handle& value) {
  return py::isinstance<py::array>(value) && py::reinterpret_borrow<py::array>(value).ndim() > 0;
}

// One value as the command line's text.
std::string value_text(const py::handle& value, const std::string& where) {
  if (is_bool(value))
    throw InvalidArgument(where + ": True/False is not a value of this option (give a number or text)");
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::int_>(value)) return py::str(value).cast<std::string>();
  if (py::isinstance<py::float_>(value) || py::hasattr(value, "__float__")) {
    double x = 0;
    try {
      x = py::reinterpret_borrow<py::object>(value).cast<double>();
    } catch (const py::error_already_set&) {
      throw InvalidArgument(where + ": " + py::repr(value).cast<std::string>() + " is not a number");
    } catch (const py::cast_error&) {
      throw InvalidArgument(where + ": " + py::repr(value).cast<std::string>() + " is not a number");
    }
    return cli::default_text(x);  // the shortest text that reads back as x; "nan", "inf" are refused by the option
  }
  throw InvalidArgument(where + ": " + py::repr(value).cast<std::string>() + " (of type " +
                        py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>() +
                        ") is not a number or text");
}

}  // namespace

void parse_keywords(CLI::App& command, const py::kwargs& kwargs, const std::string& function) {
  std::vector<std::string> argv;
  for (const auto& [key, value] : kwargs) {
    const std::string keyword = key.cast<std::string>();
    const std::string where = function + "(" + keyword + "=...)";
    const CLI::Option* option =
        keyword.find('-') == std::string::npos ? command.get_option_no_throw(option_name(keyword)) : nullptr;
    if (option == nullptr)
      throw InvalidArgument(function + ": unknown keyword '" + keyword + "' (known: " + known_keywords(command) + ")");
    if (value.is_none()) continue;
    const std::string name = option_name(keyword);
    if (option->get_expected_max() == 0) {  // a flag
      if (!is_bool(value))
        throw InvalidArgument(where + ": a flag takes True or False, not " + py::repr(value).cast<std::string>());
      if (PyObject_IsTrue(value.ptr()) == 1) argv.push_back(name);
      continue;
    }
    if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) || is_array(value)) {
      const py::list items = py::hasattr(value, "tolist") ? py::list(value.attr("tolist")())
                                                          : py::list(py::reinterpret_borrow<py::object>(value));
      if (items.empty()) throw InvalidArgument(where + ": an empty list is not a value");
      if (option->get_items_expected_max() > 1) {
        for (const py::handle item : items) argv.push_back(name), argv.push_back(value_text(item, where));
      } else {
        std::string joined;
        for (const py::handle item : items) joined += (joined.empty() ? "" : ",") + value_text(item, where);
        argv.push_back(name), argv.push_back(joined);
      }
      continue;
    }
    argv.push_back(name);
    argv.push_back(value_text(value, where));
  }
  cli::refuse_empty_values(command);
  std::reverse(argv.begin(), argv.end());  // CLI11 reads a vector from its back
  try {
    command.parse(argv);
  } catch (const CLI::ParseError& e) {
    std::string message = e.what();
    throw InvalidArgument(function + ": " + message);
  }
}

std::string keyword_help(const CLI::App& command) {
  std::string text;
  for (const CLI::Option* o : command.get_options()) {
    if (o->get_lnames().empty()) continue;
    text += "    " + keyword_name(*o);
    const std::string d = o->get_default_str();
    if (!d.empty()) text += " (default " + d + ")";
    text += ": " + o->get_description() + "\n";
  }
  return text;
}

std::string keyword_docstring(const std::string& head, const std::string& command, const CLI::App& options) {
  std::string note = kKeywordNote;
  note.replace(note.find("{command}"), 9, command);
  return head + note + keyword_help(options);
}

}  // namespace bipedlqr::python
