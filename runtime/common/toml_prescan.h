// A pre-scan of TOML text before toml++ parses it (the link tables, the gait files). toml++
// recurses on dotted keys and on nested arrays and inline tables, so a deep one overflows the
// stack; and for some non-ASCII characters outside strings and comments (U+00A1…U+0499, e.g. '²')
// toml++ 3.3's whitespace test reaches __builtin_unreachable (README.md, "Known issues"). The scan
// bounds what reaches the parser; header-only, so that every reader (and its fuzz harness) has it.
#pragma once

#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>

namespace bipedlqr {

/// The shape a TOML file may have.
struct TomlLimits {
  std::size_t max_bytes;       ///< the whole file
  std::size_t max_line_bytes;  ///< one line
  int max_key_parts;           ///< dotted parts of one key (a.b.c has 3)
  int max_nesting;             ///< arrays and inline tables, one inside another
};

/// Why `text` may not reach the parser: the line (0 for the whole file), the field ("file" for its
/// size, "toml" otherwise) and the problem, which calls the file `what` ("a link table").
struct TomlShapeProblem {
  long line = 0;
  std::string field, problem;
};

/// The first problem of `text` under `limits`, or nullopt. One pass with a light lexer (strings
/// and comments skipped, so that their dots and brackets do not count): a run of dots between
/// separators is a dotted key (a value holds at most one dot: 1.5, a time's fraction), '[' and '{'
/// nest, and a non-ASCII byte outside strings and comments is refused (TOML allows none there).
inline std::optional<TomlShapeProblem> toml_shape_problem(const std::string& text, const TomlLimits& limits,
                                                          const std::string& what) {
  if (text.size() > limits.max_bytes)
    return TomlShapeProblem{0, "file",
                            "is " + std::to_string(text.size()) + " bytes; " + what + " may have at most " +
                                std::to_string(limits.max_bytes) + " (" + std::to_string(limits.max_bytes >> 20) +
                                " MiB)"};
  enum class In { code, comment, basic, literal, multi_basic, multi_literal };
  In in = In::code;
  long line = 1;
  std::size_t line_start = 0;
  int dots = 0, depth = 0;
  const std::size_t n = text.size();
  auto problem = [&](const std::string& p) { return TomlShapeProblem{line, "toml", p}; };
  auto long_line = [&](std::size_t bytes) {
    return problem("a line of " + std::to_string(bytes) + " bytes; at most " + std::to_string(limits.max_line_bytes) +
                   " are accepted");
  };
  auto starts = [&](std::size_t i, const char* three) {
    return i + 2 < n && text[i] == three[0] && text[i + 1] == three[1] && text[i + 2] == three[2];
  };
  const std::size_t bom = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // a UTF-8 byte order mark
  for (std::size_t i = bom; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      if (i - line_start > limits.max_line_bytes) return long_line(i - line_start);
      ++line;
      line_start = i + 1;
      dots = 0;
      if (in == In::comment || in == In::basic || in == In::literal) in = In::code;  // unterminated: toml++ says so
      continue;
    }
    switch (in) {
      case In::comment:
        break;
      case In::basic:
        if (c == '\\' && i + 1 < n && text[i + 1] != '\n')
          ++i;
        else if (c == '"')
          in = In::code;
        break;
      case In::literal:
        if (c == '\'') in = In::code;
        break;
      case In::multi_basic:
      case In::multi_literal: {
        const char q = in == In::multi_basic ? '"' : '\'';
        if (in == In::multi_basic && c == '\\' && i + 1 < n && text[i + 1] != '\n') {
          ++i;
        } else if (c == q && starts(i, q == '"' ? "\"\"\"" : "'''")) {
          // Up to two more quotes before the closing three belong to the string.
          std::size_t e = i + 3;
          while (e < n && e < i + 5 && text[e] == q) ++e;
          i = e - 1;
          in = In::code;
        }
        break;
      }
      case In::code:
        if (c == '#') {
          in = In::comment;
        } else if (c == '"' || c == '\'') {
          if (starts(i, c == '"' ? "\"\"\"" : "'''")) {
            in = c == '"' ? In::multi_basic : In::multi_literal;
            i += 2;
          } else {
            in = c == '"' ? In::basic : In::literal;
          }
        } else if (c == '.') {
          if (++dots + 1 > limits.max_key_parts)
            return problem("a key of more than " + std::to_string(limits.max_key_parts) +
                           " dotted parts (a.b.c has 3; " + what + "'s keys have one)");
        } else if (c == '[' || c == '{') {
          dots = 0;
          if (++depth > limits.max_nesting)
            return problem("arrays or inline tables nested more than " + std::to_string(limits.max_nesting) + " deep");
        } else if (c == ']' || c == '}') {
          dots = 0;
          depth = depth > 0 ? depth - 1 : 0;
        } else if (c == '=' || c == ',') {
          dots = 0;
        } else if (static_cast<unsigned char>(c) >= 0x80) {
          char byte[8];
          std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(c));
          return problem(std::string("a non-ASCII byte (") + byte +
                         ") outside a string or comment; TOML allows them only inside strings and comments");
        }
        break;
    }
  }
  if (n - line_start > limits.max_line_bytes) return long_line(n - line_start);
  return std::nullopt;
}

}  // namespace bipedlqr
