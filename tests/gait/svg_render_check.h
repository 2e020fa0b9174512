// Test helper: writes an SVG into the test's output directory and renders it to PNG with
// rsvg-convert (librsvg2-bin), found at configure time (BIPEDLQR_RSVG_CONVERT). rsvg-convert
// refuses documents that are not well-formed XML or not SVG, so a zero exit status and a non-empty
// PNG mean the document parses and renders.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include <doctest/doctest.h>

#ifndef BIPEDLQR_RSVG_CONVERT
#define BIPEDLQR_RSVG_CONVERT ""
#endif
#ifndef BIPEDLQR_TEST_OUTPUT_DIR
#define BIPEDLQR_TEST_OUTPUT_DIR "."
#endif

namespace bipedlqr::plot::testing {

struct RenderResult {
  int exit_status = -1;
  std::size_t png_bytes = 0;
  bool png_signature = false;
  std::string png_path;
};

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Writes `svg` to <output dir>/<name>.svg and renders <name>.png. Fails the test (REQUIRE) if
/// rsvg-convert was not found at configure time.
inline RenderResult render_with_rsvg(const std::string& svg, const std::string& name) {
  const std::string program = BIPEDLQR_RSVG_CONVERT;
  INFO(
      "rsvg-convert was not found when the tests were configured: install librsvg2-bin "
      "(Debian) and re-run cmake");
  REQUIRE_FALSE(program.empty());
  const std::string dir = BIPEDLQR_TEST_OUTPUT_DIR;
  const std::string svg_path = dir + "/" + name + ".svg";
  RenderResult result;
  result.png_path = dir + "/" + name + ".png";
  {
    std::ofstream out(svg_path, std::ios::binary);
    REQUIRE(out.good());
    out << svg;
  }
  std::remove(result.png_path.c_str());
  const std::string command = quote(program) + " --format=png -o " + quote(result.png_path) + " " + quote(svg_path) +
                              " 2>" + quote(dir + "/" + name + ".stderr");
  const int status = std::system(command.c_str());
  result.exit_status = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  std::ifstream png(result.png_path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(png)), std::istreambuf_iterator<char>());
  result.png_bytes = bytes.size();
  result.png_signature = bytes.size() >= 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
  return result;
}

inline void check_renders(const std::string& svg, const std::string& name) {
  const RenderResult r = render_with_rsvg(svg, name);
  CAPTURE(name);
  CHECK(r.exit_status == 0);
  CHECK(r.png_bytes > 0);
  CHECK(r.png_signature);
}

}  // namespace bipedlqr::plot::testing
