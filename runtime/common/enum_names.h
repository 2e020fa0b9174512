// The one way an enum of the runtime is spelled as text: a table of (value, name) pairs per enum,
// from which its to_string() and parse_<enum>() are written. Names are the lower-case words the
// command line, JSON and CSV use.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "runtime/common/error.h"

namespace bipedlqr {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

/// The name of `value` in `names`; "unknown" for a value the table lacks (a cast integer).
template <class E, std::size_t N>
const char* enum_to_string(const EnumName<E> (&names)[N], E value) {
  for (const EnumName<E>& n : names)
    if (n.value == value) return n.name;
  return "unknown";
}

/// The value named `text`. Throws InvalidArgument "<what>: '<text>' is not one of a, b, c".
template <class E, std::size_t N>
E parse_enum(const EnumName<E> (&names)[N], std::string_view text, std::string_view what) {
  std::string known;
  for (const EnumName<E>& n : names) {
    if (text == n.name) return n.value;
    known += (known.empty() ? "" : ", ") + std::string(n.name);
  }
  throw InvalidArgument(std::string(what) + ": '" + std::string(text) + "' is not one of " + known);
}

}  // namespace bipedlqr
