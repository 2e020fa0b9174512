// The walk animation played by a browser: headless Chromium (Debian chromium, found at configure
// time as BIPEDLQR_CHROMIUM) loads the SVG inline in an HTML page whose script pauses the SMIL
// timeline, seeks two instants and writes every link's animated end points (x1.animVal, …) and
// the visible time label into the page; the dumped DOM is compared with the input frames
// interpolated at those instants.
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "runtime/plot/svg.h"
#include "runtime/plot/walk_figure.h"
#include "tests/gait/svg_render_check.h"
#include "tests/gait/walk_figure_input.h"

#ifndef BIPEDLQR_CHROMIUM
#define BIPEDLQR_CHROMIUM ""
#endif

namespace bipedlqr::plot {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The page: the SVG inline (without its XML declaration) and a script that, once the document's
// timeline runs, seeks each instant and records what the browser computed.
std::string probe_page(const std::string& svg, const std::vector<double>& instants) {
  std::string times;
  for (double t : instants) times += (times.empty() ? "" : ", ") + format_fixed(t, 6);
  return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"></head><body>\n" + svg.substr(svg.find("<svg")) +
         "<pre id=\"result\"></pre>\n<script>\n"
         "setTimeout(() => {\n"
         "  const svg = document.querySelector('svg');\n"
         "  svg.pauseAnimations();\n"
         "  const links = Array.from(svg.querySelectorAll('line'))\n"
         "      .filter(l => l.querySelector('animate[attributeName=\"x1\"]'));\n"
         "  const labels = Array.from(svg.querySelectorAll('text')).filter(e => e.querySelector('animate'));\n"
         "  let out = '';\n"
         "  for (const t of [" +
         times +
         "]) {\n"
         "    svg.setCurrentTime(t);\n"
         "    links.forEach((l, i) => { out += ['pose', t, i, l.x1.animVal.value, l.y1.animVal.value,\n"
         "                                      l.x2.animVal.value, l.y2.animVal.value].join(' ') + '\\n'; });\n"
         "    const shown = labels.filter(e => getComputedStyle(e).visibility === 'visible');\n"
         "    out += 'label ' + t + ' ' + shown.length + ' ' + shown.map(e => e.textContent).join('|') + '\\n';\n"
         "  }\n"
         "  document.getElementById('result').textContent = out + 'done\\n';\n"
         "}, 50);\n"
         "</script>\n</body></html>\n";
}

TEST_CASE("Headless Chromium plays the walk animation: the links at two instants are the frames' there") {
  const std::string chromium = BIPEDLQR_CHROMIUM;
  INFO(
      "chromium was not found when the tests were configured: run scripts/setup-deps.sh --test (Debian "
      "chromium; scripts/test.sh does) and re-run cmake");
  REQUIRE_FALSE(chromium.empty());

  testing::SyntheticWalk w;
  w.dt = 0.004;  // 501 uneven frames, resampled to 400 key frames
  w.jitter = 0.3;
  const WalkFigureInput in = testing::synthetic_walk(w);
  const std::string svg = walk_animation_svg(in);
  const std::vector<double> instants = {0.61, 1.37};  // walk time = animation time (real time, from 0)

  const std::string dir = std::string(BIPEDLQR_TEST_OUTPUT_DIR) + "/walk_animation_browser";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string page = dir + "/probe.html";
  {
    std::ofstream out(page, std::ios::binary);
    out << probe_page(svg, instants);
    REQUIRE(out.good());
  }
  // As root (CI) Chromium needs --no-sandbox; the virtual time budget lets the page's timer run
  // before the DOM is dumped, without waiting for it in real time.
  using testing::quote;
  const std::string command = quote(chromium) +
                              " --headless --no-sandbox --disable-gpu --no-first-run --disable-extensions"
                              " --mute-audio --user-data-dir=" +
                              quote(dir + "/profile") + " --virtual-time-budget=2000 --dump-dom " +
                              quote("file://" + page) + " >" + quote(dir + "/dom.html") + " 2>" +
                              quote(dir + "/chromium.stderr");
  const int status = std::system(command.c_str());
  INFO("chromium's messages: " << dir << "/chromium.stderr");
  REQUIRE((status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0));

  const std::string dom = read_file(dir + "/dom.html");
  const std::size_t begin = dom.find("<pre id=\"result\">");
  REQUIRE(begin != std::string::npos);
  const std::string result = dom.substr(begin + 17, dom.find("</pre>", begin) - begin - 17);
  INFO("the page's result:\n" << result);
  REQUIRE(result.find("done\n") != std::string::npos);

  // The browser's poses at each instant, by link.
  std::vector<std::vector<std::array<double, 4>>> seen(instants.size(),
                                                       std::vector<std::array<double, 4>>(in.link_names.size()));
  std::vector<std::vector<bool>> got(instants.size(), std::vector<bool>(in.link_names.size(), false));
  std::istringstream lines(result);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::string kind;
    double t = 0.0;
    fields >> kind >> t;
    std::size_t i = 0;
    while (i < instants.size() && std::abs(instants[i] - t) > 1e-9) ++i;
    if (kind == "pose") {
      REQUIRE(i < instants.size());
      std::size_t link = 0;
      fields >> link;
      REQUIRE(link < in.link_names.size());
      for (double& v : seen[i][link]) fields >> v;
      REQUIRE_FALSE(fields.fail());
      got[i][link] = true;
    } else if (kind == "label") {
      REQUIRE(i < instants.size());
      // One label, of the 0.05 s interval (the nice step for 2 s) and the step the instant is in.
      int shown = 0;
      fields >> shown;
      std::string text;
      std::getline(fields, text);
      CHECK(shown == 1);
      const double interval = std::floor(t / 0.05 + 1e-9) * 0.05;
      const int step = static_cast<int>(std::floor(t / w.step_time)) + 1;
      CHECK(text == " t = " + format_fixed(interval, 2) + " s · step " + std::to_string(step));
    }
  }
  double largest_error = 0.0, largest_motion = 0.0;
  std::vector<double> from_start(instants.size(), 0.0);
  for (std::size_t i = 0; i < instants.size(); ++i) {
    const auto expected = testing::reference_pose(in, instants[i]);
    for (std::size_t l = 0; l < in.link_names.size(); ++l) {
      CAPTURE(in.link_names[l]);
      CHECK(got[i][l]);
      for (int c = 0; c < 4; ++c) {
        largest_error = std::max(largest_error, std::abs(seen[i][l][c] - expected[l][c]));
        largest_motion = std::max(largest_motion, std::abs(seen[1][l][c] - seen[0][l][c]) * (i == 1));
        from_start[i] = std::max(from_start[i], std::abs(seen[i][l][c] - in.frames.front().links[l][c]));
      }
    }
  }
  CAPTURE(largest_error);
  CAPTURE(largest_motion);
  CHECK(largest_error < 3e-3);  // m: 400 key frames, 4 decimals, float animated values
  // The two instants differ as the trajectory does (the walk covers about a metre between them), and
  // neither is the static first pose a browser without SMIL would show.
  const auto a = testing::reference_pose(in, instants[0]), b = testing::reference_pose(in, instants[1]);
  double expected_motion = 0.0;
  for (std::size_t l = 0; l < a.size(); ++l) {
    for (int c = 0; c < 4; ++c) expected_motion = std::max(expected_motion, std::abs(b[l][c] - a[l][c]));
  }
  CHECK(expected_motion > 0.3);
  CHECK(std::abs(largest_motion - expected_motion) < 3e-3);
  for (double d : from_start) CHECK(d > 0.3);
}

}  // namespace
}  // namespace bipedlqr::plot
