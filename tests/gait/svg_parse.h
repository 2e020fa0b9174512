// Test helper: just enough XML reading for the SVG the plots write — whether the tags balance, an
// element's attributes, the animated lines of a walk animation and their SMIL <animate>s.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace bipedlqr::plot::testing {

/// Empty if every start tag is closed in order and there is one root element; else what is wrong.
inline std::string tag_balance_error(const std::string& xml) {
  std::vector<std::string> open;
  int roots = 0;
  for (std::size_t at = xml.find('<'); at != std::string::npos; at = xml.find('<', at + 1)) {
    if (xml.compare(at, 2, "<?") == 0 || xml.compare(at, 4, "<!--") == 0) continue;
    const std::size_t end = xml.find('>', at);
    if (end == std::string::npos) return "a tag at " + std::to_string(at) + " is not closed by '>'";
    const std::string tag = xml.substr(at + 1, end - at - 1);
    if (tag.empty()) return "an empty tag at " + std::to_string(at);
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || open.back() != name) {
        return "</" + name + "> at " + std::to_string(at) + " closes " + (open.empty() ? "nothing" : open.back());
      }
      open.pop_back();
      continue;
    }
    if (open.empty()) ++roots;
    if (tag.back() == '/') continue;
    open.push_back(tag.substr(0, tag.find_first_of(" \t\n")));
  }
  if (!open.empty()) return "<" + open.back() + "> is never closed";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return {};
}

/// The attributes of the start tag that begins at `at` (xml[at] == '<'), entities left as written.
inline std::map<std::string, std::string> attributes_at(const std::string& xml, std::size_t at) {
  std::map<std::string, std::string> out;
  const std::size_t end = xml.find('>', at);
  std::size_t p = xml.find_first_of(" \t\n", at);
  while (p < end) {
    const std::size_t eq = xml.find('=', p);
    if (eq == std::string::npos || eq > end) break;
    const std::size_t name_start = xml.find_first_not_of(" \t\n", p);
    const std::size_t open_quote = eq + 1;
    const std::size_t close_quote = xml.find('"', open_quote + 1);
    out[xml.substr(name_start, eq - name_start)] = xml.substr(open_quote + 1, close_quote - open_quote - 1);
    p = close_quote + 1;
  }
  return out;
}

/// Splits "a;b;c" at ';'.
inline std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (std::size_t at = list.find(';'); at != std::string::npos; at = list.find(';', from)) {
    out.push_back(list.substr(from, at - from));
    from = at + 1;
  }
  out.push_back(list.substr(from));
  return out;
}

struct AnimatedLine {
  std::map<std::string, std::string> attributes;                         ///< the <line>'s own
  std::map<std::string, std::map<std::string, std::string>> animations;  ///< by attributeName
};

/// The <line> elements that have <animate> children, in document order.
inline std::vector<AnimatedLine> animated_lines(const std::string& xml) {
  std::vector<AnimatedLine> lines;
  for (std::size_t at = xml.find("<line "); at != std::string::npos; at = xml.find("<line ", at + 1)) {
    const std::size_t end = xml.find('>', at);
    if (xml[end - 1] == '/') continue;
    AnimatedLine line;
    line.attributes = attributes_at(xml, at);
    const std::size_t close = xml.find("</line>", end);
    for (std::size_t a = xml.find("<animate ", end); a != std::string::npos && a < close;
         a = xml.find("<animate ", a + 1)) {
      auto attrs = attributes_at(xml, a);
      line.animations[attrs["attributeName"]] = attrs;
    }
    lines.push_back(line);
  }
  return lines;
}

inline std::size_t count_of(const std::string& s, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

}  // namespace bipedlqr::plot::testing
