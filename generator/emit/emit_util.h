// Text helpers that the emitters of generator/emit and bipedgen's main share (internal: not part of
// bipedgen_core's interface): joining, and escaping what comes from outside (a link table's label,
// a file name) into a // comment or a string literal of the generated code.
#pragma once

#include <string>
#include <vector>

namespace bipedlqr::gen {

/// The items of v separated by sep.
inline std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

namespace emit_detail {

/// The length of the well-formed UTF-8 sequence at s[i] (1 for ASCII), or 0 if the bytes there are
/// not one (a stray continuation byte, an overlong form, a surrogate, beyond U+10FFFF, cut short);
/// its code point in *cp.
inline size_t utf8_at(const std::string& s, size_t i, char32_t* cp) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  char32_t v = n == 1 ? c : c & (0x7F >> n);
  for (size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    v = (v << 6) | (b(i + k) & 0x3F);
  }
  static const char32_t smallest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (v < smallest[n] || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF)) return 0;
  *cp = v;
  return n;
}

/// Characters that change how source text reads or lays out without being seen: C0 and C1 controls
/// (newlines among them), DEL, and Unicode's bidirectional and line controls (GCC warns of unpaired
/// bidirectional ones, -Wbidi-chars, which the kernels' -Werror turns into an error).
inline bool is_control(char32_t cp) {
  return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F) || cp == 0x061C || cp == 0x200E || cp == 0x200F ||
         (cp >= 0x2028 && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069);
}

}  // namespace emit_detail

/// `text` made safe to sit in a // comment: a control character (a newline would end the comment
/// and let the rest be code), a byte that is not UTF-8 and a backslash at the end (which would
/// splice the next line into the comment) become '?'; "*/" and "/*" get a space, and "??" becomes
/// "? ?" (a trigraph in a compiler that still reads them). Other UTF-8 is kept.
inline std::string comment_text(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const size_t n = emit_detail::utf8_at(text, i, &cp);
    if (n == 0 || emit_detail::is_control(cp)) {
      out += cp == '\t' && n ? ' ' : '?';
      i += n ? n : 1;
      continue;
    }
    const char c = text[i];
    if (!out.empty() &&
        ((out.back() == '*' && c == '/') || (out.back() == '/' && c == '*') || (out.back() == '?' && c == '?')))
      out += ' ';
    out.append(text, i, n);
    i += n;
  }
  // A trailing backslash, even before blanks (GCC splices those too), would continue the comment.
  size_t end = out.find_last_not_of(' ');
  if (end != std::string::npos && out[end] == '\\') out[end] = '?';
  return out;
}

/// `text` as a C++ string literal, quotes included, that reads back as the same bytes: backslash
/// and quote escaped, control characters and bytes that are not UTF-8 as three-digit octal escapes
/// (which, unlike \x, cannot run on into a following digit), "??" as "?\?" (no trigraph). Other
/// UTF-8 is kept as it is.
inline std::string string_literal(const std::string& text) {
  std::string out = "\"";
  for (size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const size_t n = emit_detail::utf8_at(text, i, &cp);
    const char c = text[i];
    if (n == 0 || emit_detail::is_control(cp)) {
      for (size_t k = 0; k < (n ? n : 1); ++k) {
        const auto b = static_cast<unsigned char>(text[i + k]);
        out += {'\\', static_cast<char>('0' + (b >> 6)), static_cast<char>('0' + ((b >> 3) & 7)),
                static_cast<char>('0' + (b & 7))};
      }
      i += n ? n : 1;
      continue;
    }
    if (c == '\\' || c == '"' || (c == '?' && out.back() == '?')) out += '\\';
    out.append(text, i, n);
    i += n;
  }
  return out + "\"";
}

/// The items of v as C++ string literals separated by ", "; an empty v gives one empty literal, so
/// that the array it initializes is never zero-sized (which C++ forbids).
inline std::string quoted_list(const std::vector<std::string>& v) {
  std::vector<std::string> q;
  for (const auto& s : v) q.push_back(string_literal(s));
  return q.empty() ? "\"\"" : join(q, ", ");
}

}  // namespace bipedlqr::gen
