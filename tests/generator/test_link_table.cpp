// Validation of link tables: every bad table is refused with a LinkTableError whose message names
// the file, the line and the field ("bad.toml:<line>: <field>: <problem>"). Each bad table is the
// text of models/leines2010.toml with exactly one edit, so the edit is what the parser must catch.
#include <doctest/doctest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "generator/model/link_table.h"

using bipedlqr::gen::cpp_identifier;
using bipedlqr::gen::LinkTable;
using bipedlqr::gen::LinkTableError;
using bipedlqr::gen::parse_link_table;
using bipedlqr::gen::phase_name;
using bipedlqr::gen::read_link_table;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, "cannot open " << path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string& base() {
  static const std::string text = slurp(MODELS_DIR "/leines2010.toml");
  return text;
}

size_t count_of(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

long line_at(const std::string& text, size_t pos) {
  long line = 1;
  for (size_t i = 0; i < pos && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

/// The 1-based line of the only occurrence of `needle` in `text`.
long line_of(const std::string& text, const std::string& needle) {
  REQUIRE_MESSAGE(count_of(text, needle) == 1, "'" << needle << "' must occur exactly once");
  return line_at(text, text.find(needle));
}

/// The line of the `[[...]]` header of the table holding the only occurrence of `anchor`.
long header_line(const std::string& text, const std::string& anchor) {
  REQUIRE(count_of(text, anchor) == 1);
  size_t h = text.rfind("\n[[", text.find(anchor));
  REQUIRE(h != std::string::npos);
  return line_at(text, h + 1);
}

struct Bad {
  std::string text;
  long line;  ///< the line of the edit
};

/// `src` with the first `old` at or after `anchor` (which must occur exactly once) replaced by `repl`.
Bad edit(const std::string& anchor, const std::string& old, const std::string& repl, const std::string& src = base()) {
  REQUIRE_MESSAGE(count_of(src, anchor) == 1, "anchor '" << anchor << "' must occur exactly once");
  size_t pos = src.find(old, src.find(anchor));
  REQUIRE_MESSAGE(pos != std::string::npos, "'" << old << "' not found after '" << anchor << "'");
  std::string text = src;
  text.replace(pos, old.size(), repl);
  REQUIRE(text != src);
  return {text, line_at(text, pos)};
}

/// `src` with the line `added` inserted after the first `old` at or after `anchor`; the Bad's line is the new line's.
Bad add_after(const std::string& anchor, const std::string& old, const std::string& added) {
  Bad b = edit(anchor, old, old + "\n" + added);
  b.line += static_cast<long>(count_of(old, "\n")) + 1;
  return b;
}

// Anchors: the unique first line of each [[link]] / [[foot]] table of leines2010.toml.
const std::string kTorso = "name = \"torso\"";
const std::string kRightThigh = "name = \"right_thigh\"";
const std::string kRightShank = "name = \"right_shank\"";  // link[2]
const std::string kLeftThigh = "name = \"left_thigh\"";
const std::string kLeftShank = "name = \"left_shank\"";  // link[4]
const std::string kRightFoot = "name = \"right\"";       // foot[0]
const std::string kLeftFoot = "name = \"left\"";         // foot[1]

/// Parsing `text` as "bad.toml" throws a LinkTableError at `line` naming `field`; its problem
/// text contains `problem`.
void expect_error(const std::string& text, long line, const std::string& field, const std::string& problem) {
  const std::string where = "bad.toml:" + std::to_string(line) + ": " + field + ": ";
  INFO("expected: " << where << "..." << problem);
  bool threw = false;
  try {
    parse_link_table(text, "bad.toml");
  } catch (const LinkTableError& e) {
    threw = true;
    const std::string what = e.what();
    INFO("what(): " << what);
    CHECK(what.rfind(where, 0) == 0);  // begins with file:line: field:
    CHECK(what.find(problem, where.size()) != std::string::npos);
    CHECK(e.file() == "bad.toml");
    CHECK(e.line() == line);
    CHECK(e.field() == field);
  } catch (const std::exception& e) {
    FAIL("threw something other than LinkTableError: " << e.what());
  }
  CHECK_MESSAGE(threw, "the table was accepted");
}

void expect_error(const Bad& bad, const std::string& field, const std::string& problem) {
  expect_error(bad.text, bad.line, field, problem);
}

}  // namespace

TEST_CASE("link table: the shipped models parse") {
  for (const char* name : {"leines2010", "leines2010-anatomical", "five-link-walker"}) {
    CAPTURE(name);
    const std::string path = std::string(MODELS_DIR) + "/" + name + ".toml";
    LinkTable t = read_link_table(path);
    CHECK(t.name == name);
    CHECK(t.file == path);
    CHECK(t.gravity == doctest::Approx(9.81));
    REQUIRE(t.links.size() == 5);
    REQUIRE(t.feet.size() == 2);
    CHECK(t.links[0].parent.empty());
    for (size_t i = 1; i < t.links.size(); ++i) {
      CHECK(t.link_index(t.links[i].parent) >= 0);
      CHECK(!t.links[i].joint.empty());
    }
    for (const auto& L : t.links) {
      CHECK(L.mass > 0);
      CHECK(L.length > 0);
      CHECK(L.inertia > 0);
      CHECK(L.com >= 0);
      CHECK(L.com <= L.length);
    }
    CHECK(t.feet[0].name == "right");
    CHECK(t.feet[1].name == "left");
    CHECK(t.content_hash.size() == 16);
    CHECK(t.content_hash == parse_link_table(slurp(path), "other.toml").content_hash);
  }
  LinkTable t = parse_link_table(base(), "leines2010.toml");
  CHECK(t.links[2].name == "right_shank");
  CHECK(t.links[2].line == header_line(base(), kRightShank));
  CHECK(t.feet[0].coordinates ==
        std::vector<std::string>{"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"});
}

TEST_CASE("link table: an unreadable file names the file") {
  try {
    read_link_table(MODELS_DIR "/no-such-model.toml");
    FAIL("a missing file was accepted");
  } catch (const LinkTableError& e) {
    CHECK(std::string(e.what()).find(MODELS_DIR "/no-such-model.toml") == 0);
    CHECK(e.field() == "file");
  }
}

TEST_CASE("link table: the edits below are one change each from a valid table") {
  // Edits that keep the table valid, so that each bad case fails only for its own edit.
  CHECK_NOTHROW(parse_link_table(edit(kRightShank, "com = 0.1935", "com = 0.4403").text, "ok.toml"));  // at the end
  CHECK_NOTHROW(parse_link_table(edit(kRightShank, "mass = 4.38", "mass = 4").text, "ok.toml"));       // an integer
  CHECK_NOTHROW(parse_link_table(add_after(kRightShank, "inertia = 0.0739", "parent_at = 0.4222").text, "ok.toml"));
  CHECK_NOTHROW(parse_link_table(edit(kRightFoot, "coordinates = [", "# coordinates = [").text, "ok.toml"));
  CHECK_NOTHROW(parse_link_table(add_after(kRightFoot, "ankle = \"right_ankle\"", "at = 0.3").text, "ok.toml"));
}

TEST_CASE("link table: malformed TOML") {
  expect_error(edit(kRightShank, "mass = 4.38", "mass = = 4.38"), "toml", "");
  expect_error(edit(kRightShank, "name = \"right_shank\"", "name = \"right_shank"), "toml", "");
  expect_error(add_after(kRightShank, "mass = 4.38", "mass = 4.38"), "toml", "");  // redefined key
  expect_error(edit(kRightShank, "length = 0.4403", "length = 0.44.03"), "toml", "");
  expect_error(edit(kLeftFoot, "coordinates = [\"left_knee\",", "coordinates = [\"left_knee\" "), "toml", "");
  // An unclosed array: toml++ reports where the array became malformed, within the [[foot]] table.
  const Bad unclosed = edit(kLeftFoot, "\"right_knee\"]", "\"right_knee\"");
  try {
    parse_link_table(unclosed.text, "bad.toml");
    FAIL("accepted");
  } catch (const LinkTableError& e) {
    CHECK(std::string(e.what()).rfind("bad.toml:", 0) == 0);
    CHECK(e.field() == "toml");
    CHECK(e.line() >= unclosed.line);
  }
}

TEST_CASE("link table: tree structure") {
  SUBCASE("unknown parent") {
    expect_error(edit(kRightShank, "parent = \"right_thigh\"", "parent = \"right_thig\""), "link[2].parent",
                 "unknown parent link 'right_thig'");
  }
  SUBCASE("a cycle below the root") {
    // right_thigh <-> right_shank; the torso stays the root.
    expect_error(edit(kRightThigh, "parent = \"torso\"", "parent = \"right_shank\""), "link[1].parent", "cycle");
  }
  SUBCASE("a cycle through every would-be root") {
    // torso -> left_shank -> left_thigh -> torso: no root left.
    expect_error(edit(kTorso, "length = 0.8462", "parent = \"left_shank\"\njoint = \"waist\"\nlength = 0.8462"),
                 "link[0].parent", "cycle");
  }
  SUBCASE("a link its own parent") {
    expect_error(edit(kRightShank, "parent = \"right_thigh\"", "parent = \"right_shank\""), "link[2].parent", "cycle");
  }
  SUBCASE("two roots") {
    Bad b = edit(kRightShank, "parent = \"right_thigh\"\njoint = \"right_knee\"\n", "");
    expect_error(b.text, header_line(b.text, kRightShank), "link[2].parent", "second root");
  }
  SUBCASE("a parent without a joint, a joint without a parent") {
    // The missing field is named, at its table's header.
    Bad b = edit(kRightShank, "joint = \"right_knee\"\n", "");
    expect_error(b.text, header_line(b.text, kRightShank), "link[2].joint", "needs the joint's name");
    b = edit(kRightShank, "parent = \"right_thigh\"\n", "");
    expect_error(b.text, header_line(b.text, kRightShank), "link[2].parent", "needs a parent");
  }
  SUBCASE("joint positions outside the links") {
    expect_error(add_after(kRightShank, "inertia = 0.0739", "parent_at = 0.5"), "link[2].parent_at",
                 "outside the parent link 'right_thigh'");
    expect_error(add_after(kRightShank, "inertia = 0.0739", "parent_at = -0.1"), "link[2].parent_at", "outside");
    expect_error(add_after(kRightShank, "inertia = 0.0739", "joint_at = 0.5"), "link[2].joint_at", "outside the link");
    expect_error(add_after(kTorso, "inertia = 11.075", "joint_at = 0.1"), "link[0].joint_at", "root link has no joint");
  }
}

TEST_CASE("link table: missing fields") {
  for (const char* field : {"length", "com", "mass", "inertia"}) {
    CAPTURE(field);
    // Remove the field's whole line from link[2] (right_shank).
    const std::string& src = base();
    size_t anchor = src.find(kRightShank);
    size_t start = src.find(std::string("\n") + field + " = ", anchor);
    REQUIRE(start != std::string::npos);
    size_t end = src.find('\n', start + 1);
    std::string text = src.substr(0, start) + src.substr(end);
    expect_error(text, header_line(text, kRightShank), std::string("link[2].") + field, "missing required field");
  }
  {
    Bad b = edit(kRightShank, "name = \"right_shank\"\n", "");
    // Without its name the table has no anchor; its header is the third [[link]].
    size_t h = 0;
    for (int i = 0; i < 3; ++i) h = b.text.find("[[link]]", h + 1);
    expect_error(b.text, line_at(b.text, h), "link[2].name", "missing required field");
  }
  {
    Bad b = edit(kRightFoot, "ankle = \"right_ankle\"\n", "");
    expect_error(b.text, header_line(b.text, kRightFoot), "foot[0].ankle", "missing required field");
  }
  {
    Bad b = edit(kLeftFoot, "link = \"left_shank\"\n", "");
    expect_error(b.text, header_line(b.text, kLeftFoot), "foot[1].link", "missing required field");
  }
  {
    Bad b = edit("[model]", "gravity = 9.81\n", "");
    expect_error(b.text, line_of(b.text, "[model]"), "model.gravity", "missing required field");
  }
  {
    Bad b = edit("[model]", "name = \"leines2010\"\n", "");
    expect_error(b.text, line_of(b.text, "[model]"), "model.name", "missing required field");
  }
}

TEST_CASE("link table: zero or negative mass, length, inertia") {
  const std::vector<std::pair<std::string, std::string>> fields = {
      {"mass", "mass = 4.38"}, {"length", "length = 0.4403"}, {"inertia", "inertia = 0.0739"}};
  for (const auto& entry : fields) {
    const auto& field = entry.first;
    const auto& line = entry.second;  // not bound: CAPTURE cannot capture a binding in C++17
    for (const char* value : {"0.0", "0", "-0.0", "-1.5", "-3", "1e-400"}) {  // 1e-400 rounds to 0
      CAPTURE(field);
      CAPTURE(value);
      expect_error(edit(kRightShank, line, field + " = " + value), "link[2]." + field, "must be positive");
    }
  }
  expect_error(edit("[model]", "gravity = 9.81", "gravity = -9.81"), "model.gravity", "non-negative");
}

TEST_CASE("link table: optional actuator torque limits") {
  LinkTable t = parse_link_table(add_after(kRightShank, "inertia = 0.0739", "torque_limit = 250.5").text, "ok.toml");
  CHECK(t.links[2].torque_limit == 250.5);
  CHECK_FALSE(t.links[1].torque_limit.has_value());
  t = parse_link_table(add_after(kRightFoot, "ankle = \"right_ankle\"", "ankle_torque_limit = 400").text, "ok.toml");
  CHECK(t.feet[0].ankle_torque_limit == 400.0);
  CHECK_FALSE(t.feet[1].ankle_torque_limit.has_value());
  for (const char* value : {"0", "-10", "1e-400"}) {
    CAPTURE(value);
    expect_error(add_after(kRightShank, "inertia = 0.0739", std::string("torque_limit = ") + value),
                 "link[2].torque_limit", "must be positive");
    expect_error(add_after(kRightFoot, "ankle = \"right_ankle\"", std::string("ankle_torque_limit = ") + value),
                 "foot[0].ankle_torque_limit", "must be positive");
  }
  expect_error(add_after(kRightShank, "inertia = 0.0739", "torque_limit = \"lots\""), "link[2].torque_limit",
               "must be a number");
  expect_error(add_after(kTorso, "inertia = 11.075", "torque_limit = 100"), "link[0].torque_limit",
               "root link has no joint");
}

TEST_CASE("link table: centre of mass outside the link") {
  expect_error(edit(kRightShank, "com = 0.1935", "com = 0.4404"), "link[2].com", "outside the link");
  expect_error(edit(kRightShank, "com = 0.1935", "com = -0.01"), "link[2].com", "outside the link");
  expect_error(edit(kTorso, "com = 0.0", "com = 1.0"), "link[0].com", "outside the link");
}

TEST_CASE("link table: non-finite numbers") {
  const std::vector<std::pair<std::string, std::string>> fields = {
      {"mass", "mass = 4.38"}, {"length", "length = 0.4403"}, {"inertia", "inertia = 0.0739"}, {"com", "com = 0.1935"}};
  for (const auto& entry : fields) {
    const auto& field = entry.first;
    const auto& line = entry.second;  // not bound: CAPTURE cannot capture a binding in C++17
    for (const char* value : {"nan", "+nan", "-nan", "inf", "+inf", "-inf"}) {
      CAPTURE(field);
      CAPTURE(value);
      expect_error(edit(kRightShank, line, field + " = " + value), "link[2]." + field, "must be finite");
    }
  }
  expect_error(edit("[model]", "gravity = 9.81", "gravity = inf"), "model.gravity", "must be finite");
  expect_error(edit("[model]", "gravity = 9.81", "gravity = nan"), "model.gravity", "must be finite");
  expect_error(add_after(kRightShank, "inertia = 0.0739", "parent_at = nan"), "link[2].parent_at", "must be finite");
  expect_error(add_after(kRightShank, "inertia = 0.0739", "joint_at = -inf"), "link[2].joint_at", "must be finite");
  expect_error(add_after(kRightFoot, "ankle = \"right_ankle\"", "at = inf"), "foot[0].at", "must be finite");
}

TEST_CASE("link table: wrong types") {
  expect_error(edit(kRightShank, "mass = 4.38", "mass = \"4.38\""), "link[2].mass", "must be a number");
  expect_error(edit(kRightShank, "mass = 4.38", "mass = true"), "link[2].mass", "must be a number");
  expect_error(edit(kRightShank, "parent = \"right_thigh\"", "parent = 3"), "link[2].parent", "must be a string");
  expect_error(edit(kRightShank, "joint = \"right_knee\"", "joint = \"right knee\""), "link[2].joint", "is not a name");
  expect_error(edit("[model]", "name = \"leines2010\"", "name = \"leines 2010\""), "model.name", "may hold only");
}

TEST_CASE("link table: unknown fields") {
  expect_error(edit(kRightShank, "mass = 4.38", "masss = 4.38"), "link[2].masss", "unknown field");
  expect_error(add_after("[model]", "gravity = 9.81", "gravitation = 9.81"), "model.gravitation", "unknown field");
  expect_error(add_after(kLeftFoot, "ankle = \"left_ankle\"", "toe = 0.1"), "foot[1].toe", "unknown field");
  expect_error(edit("[model]", "[model]", "version = 2\n\n[model]"), "version", "unknown field");
}

TEST_CASE("link table: duplicate names") {
  expect_error(edit(kLeftShank, kLeftShank, "name = \"right_shank\""), "link[4].name", "duplicate link 'right_shank'");
  expect_error(edit(kLeftShank, "joint = \"left_knee\"", "joint = \"right_knee\""), "link[4].joint",
               "duplicate joint 'right_knee'");
  expect_error(edit(kLeftFoot, kLeftFoot, "name = \"right\""), "foot[1].name", "duplicate foot 'right'");
  expect_error(edit(kLeftFoot, "ankle = \"left_ankle\"", "ankle = \"right_ankle\""), "foot[1].ankle",
               "duplicate ankle 'right_ankle'");
  expect_error(edit(kLeftFoot, "link = \"left_shank\"", "link = \"right_shank\""), "foot[1].link",
               "both feet on link 'right_shank'");
  expect_error(edit(kRightFoot, "ankle = \"right_ankle\"", "ankle = \"right_knee\""), "foot[0].ankle",
               "already the name of a joint");
  expect_error(edit(kRightFoot, "ankle = \"right_ankle\"", "ankle = \"torso\""), "foot[0].ankle",
               "already the name of a link");
}

TEST_CASE("link table: wrong number of feet") {
  const std::string& src = base();
  const size_t second = src.find("[[foot]]", src.find("[[foot]]") + 1);
  REQUIRE(second != std::string::npos);
  const std::string one_foot = src.substr(0, second);
  expect_error(one_foot, line_of(one_foot, "[[foot]]"), "foot", "exactly two [[foot]] tables");
  const std::string three_feet = src + "\n[[foot]]\nname = \"third\"\nlink = \"torso\"\nankle = \"third_ankle\"\n";
  expect_error(three_feet, line_at(three_feet, three_feet.find("[[foot]]")), "foot", "exactly two [[foot]] tables");
  const std::string no_feet = src.substr(0, src.find("[[foot]]"));
  expect_error(no_feet, 1, "foot", "exactly two [[foot]] tables");
}

TEST_CASE("link table: a foot on an unknown link") {
  expect_error(edit(kRightFoot, "link = \"right_shank\"", "link = \"right_foot\""), "foot[0].link",
               "unknown link 'right_foot'");
  expect_error(add_after(kRightFoot, "ankle = \"right_ankle\"", "at = 0.5"), "foot[0].at",
               "outside the link 'right_shank'");
}

TEST_CASE("link table: bad coordinates lists") {
  const std::string old = "coordinates = [\"right_knee\", \"right_hip\", \"left_hip\", \"right_ankle\", \"left_knee\"]";
  const auto bad = [&](const std::string& repl) { return edit(kRightFoot, old, repl); };
  SUBCASE("a joint missing") {
    expect_error(bad(R"(coordinates = ["right_knee", "right_hip", "left_hip", "right_ankle"])"), "foot[0].coordinates",
                 "must list exactly");
  }
  SUBCASE("an unknown joint") {
    expect_error(bad(R"(coordinates = ["right_knee", "right_hip", "left_hip", "right_ankle", "left_kne"])"),
                 "foot[0].coordinates", "must list exactly");
  }
  SUBCASE("an extra joint") {
    expect_error(bad(R"(coordinates = ["right_knee", "right_hip", "left_hip", "right_ankle", "left_knee", "waist"])"),
                 "foot[0].coordinates", "must list exactly");
  }
  SUBCASE("the other foot's ankle instead of this one's") {
    expect_error(bad(R"(coordinates = ["right_knee", "right_hip", "left_hip", "left_ankle", "left_knee"])"),
                 "foot[0].coordinates", "must list exactly");
  }
  SUBCASE("a joint twice") {
    expect_error(
        bad(R"(coordinates = ["right_knee", "right_hip", "left_hip", "right_ankle", "left_knee", "right_hip"])"),
        "foot[0].coordinates", "twice");
  }
  SUBCASE("an empty list") { expect_error(bad("coordinates = []"), "foot[0].coordinates", "must list exactly"); }
  SUBCASE("not an array of names") {
    expect_error(bad("coordinates = \"right_knee\""), "foot[0].coordinates", "must be an array of names");
    expect_error(bad(R"(coordinates = ["right_knee", "right_hip", "left_hip", "right_ankle", 5])"),
                 "foot[0].coordinates", "must be an array of names");
    expect_error(bad(R"(coordinates = ["right_knee", "right_hip", "left_hip", "right ankle", "left_knee"])"),
                 "foot[0].coordinates", "must be an array of names");
  }
}

TEST_CASE("link table: top-level tables of the wrong shape") {
  // Small hand-written tables; the offending key sits on line 3 after a comment and a blank line.
  const std::string model = "[model]\nname = \"m\"\ngravity = 9.81\n";
  const std::string link = "[[link]]\nname = \"a\"\nlength = 1.0\ncom = 0.5\nmass = 1.0\ninertia = 0.1\n";
  expect_error("# a table\n\nmodel = 5\n" + link, 3, "model", "must be a table");
  expect_error("# a table\n\nlink = 5\n" + model, 3, "link", "no [[link]] tables");
  expect_error("# a table\n\nlink = [1, 2]\n" + model, 3, "link", "must be an array of tables");
  expect_error("# a table\n\nfoot = \"x\"\n" + model + link, 3, "foot", "exactly two [[foot]] tables");
  expect_error("# a table\n\nfoot = [1, 2]\n" + model + link, 3, "foot", "must be an array of tables");
  expect_error("# a table\n\n" + link, 1, "model", "missing [model] table");
}

TEST_CASE("link table: what reaches the TOML parser is bounded first") {
  // Regression: a dotted key of 60 000 parts (120 KB) overflowed the stack inside toml++ (SIGSEGV).
  std::string deep = "a";
  for (int i = 1; i < 60000; ++i) deep += ".a";
  expect_error(deep + " = 1\n", 1, "toml", "more than 64 dotted parts");
  expect_error("[model]\nname = \"m\"\n[" + deep + "]\n", 3, "toml", "more than 64 dotted parts");
  expect_error("x = " + std::string(100000, '[') + std::string(100000, ']') + "\n", 1, "toml", "nested more than 64");
  std::string lines = "x = ";
  for (int i = 0; i < 100; ++i) lines += "[\n";
  expect_error(lines, 65, "toml", "nested more than 64");  // the 65th '[' opens on line 65
  expect_error("x = " + std::string(100000, '{'), 1, "toml", "nested more than 64");
  expect_error("# a comment\nx = \"" + std::string(70000, 'a') + "\"\n", 2, "toml", "a line of 70006 bytes");
  std::string big;
  while (big.size() <= (8u << 20)) big += "# a comment line of a huge file\n";
  expect_error(big, 0, "file", "at most 8388608");
  // Regression (fuzz/corpus/link_table/regress-superscript-two*.toml): a non-ASCII character outside
  // strings and comments made toml++ reach __builtin_unreachable ('²' is U+00B2); TOML allows none.
  expect_error("\xC2\xB2", 1, "toml", "a non-ASCII byte (0xC2) outside a string or comment");
  expect_error("[model]\ngravity = 9.81 m/s\xC2\xB2\n", 2, "toml", "a non-ASCII byte (0xC2)");
  expect_error("[model]\nname = \"m\"\n\xE2\x80\x83x = 1\n", 3, "toml", "a non-ASCII byte (0xE2)");  // em space

  // At the limits the text reaches the parser (which then finds an unknown field, not a bad shape).
  std::string key = "a";
  for (int i = 1; i < 64; ++i) key += " . a";  // 64 parts, with the blanks TOML allows
  expect_error(key + " = 1\n", 1, "a", "unknown field");
  expect_error("x = " + std::string(64, '[') + std::string(64, ']') + "\n", 1, "x", "unknown field");
  // Dots and brackets inside strings and comments, and in values, do not count.
  const std::string dots(200, '.'), brackets(200, '[');
  expect_error("x = \"" + dots + brackets + "\" # " + dots + brackets + "\ny = '" + dots + "'\nz = \"\"\"" + dots +
                   "\n" + brackets + "\"\"\"\"\nw = '''" + dots + "'''''\nv = [1.5, 2.5, 1979-05-27T07:32:00.999]\n",
               6, "v", "unknown field");
  // Non-ASCII text inside strings and comments, and a leading byte order mark, is TOML.
  expect_error("\xEF\xBB\xBFx = \"m/s\xC2\xB2\" # m/s\xC2\xB2\ny = '\xC2\xB2'\n", 1, "x", "unknown field");
}

TEST_CASE("link table: a directory is not a link table") {
  try {
    read_link_table(MODELS_DIR);
    FAIL("a directory was accepted");
  } catch (const LinkTableError& e) {
    CHECK(std::string(e.what()) == MODELS_DIR ":0: file: is a directory, not a link table");
  }
}

namespace {

/// A chain of `n` links l0 (the root) … l<n−1>, joints j1 … j<n−1>, a foot at each end. Each link's
/// `extra` text, if any, follows its fields.
std::string chain_table(int n, const std::function<std::string(int)>& extra = {}) {
  std::string t = "[model]\nname = \"chain\"\ngravity = 9.81\n";
  for (int i = 0; i < n; ++i) {
    t += "\n[[link]]\nname = \"l" + std::to_string(i) + "\"\n";
    if (i > 0) t += "parent = \"l" + std::to_string(i - 1) + "\"\njoint = \"j" + std::to_string(i) + "\"\n";
    t += "length = 0.5\ncom = 0.25\nmass = 1.0\ninertia = 0.02\n";
    if (extra) t += extra(i);
  }
  t += "\n[[foot]]\nname = \"right\"\nlink = \"l" + std::to_string(n - 1) + "\"\nankle = \"right_ankle\"\n";
  t += "\n[[foot]]\nname = \"left\"\nlink = \"l0\"\nankle = \"left_ankle\"\nat = 0.0\n";
  return t;
}

}  // namespace

// Regression: validating a table of 10 001 links took 423 s (every parent looked up by a linear
// search, once per link of every link's parent chain: n³). It is linear now; ctest runs this case
// alone, under a TIMEOUT, as generator.link_table_large.
TEST_CASE("link table: large: 10 001 links in a chain are validated") {
  const int n = 10001;
  const LinkTable t = parse_link_table(chain_table(n), "chain.toml");
  REQUIRE(t.links.size() == static_cast<size_t>(n));
  CHECK(t.links.back().parent == "l9999");
  CHECK(t.feet[0].link == "l10000");

  // The checks that walk the tree still find what they must, at the far end of the chain.
  std::string text = chain_table(n);
  const std::string last_parent = "parent = \"l9999\"";
  text.replace(text.find(last_parent), last_parent.size(), "parent = \"l99999\"");
  CHECK_THROWS_WITH_AS(parse_link_table(text, "chain.toml"), doctest::Contains("unknown parent link 'l99999'"),
                       LinkTableError);
  // The root's parent is the last link: one cycle through every link, found at link[0].
  text = chain_table(n);
  text.replace(text.find("name = \"l0\"\n"), 11, "name = \"l0\"\nparent = \"l10000\"\njoint = \"j0\"");
  try {
    parse_link_table(text, "chain.toml");
    FAIL("a cycle was accepted");
  } catch (const LinkTableError& e) {
    CHECK(e.field() == "link[0].parent");
    CHECK(std::string(e.what()).find("is a cycle (l0 -> l10000 -> l9999 -> l9998 -> l9997 -> l9996 -> ...)") !=
          std::string::npos);
  }
}

TEST_CASE("link table: a chain that runs into a cycle names the cycle") {
  // l2 ↔ l3 is a cycle, and the link 'hang' hangs from it; as link[0] it is the first one walked.
  std::string text = chain_table(5);
  text.replace(text.find("name = \"l2\"\nparent = \"l1\""), 25, "name = \"l2\"\nparent = \"l3\"");
  text =
      "[[link]]\nname = \"hang\"\nparent = \"l3\"\njoint = \"jh\"\nlength = 0.5\ncom = 0.25\nmass = 1.0\n"
      "inertia = 0.02\n\n" +
      text;
  expect_error(text, 3, "link[0].parent", "the parent chain of 'hang' runs into a cycle (l3 -> l2 -> l3)");
}

TEST_CASE("link table: numbers a kernel cannot hold") {
  // Regression: mass, length or gravity = 1e308 failed later, in the symbolic stage, naming no file,
  // line or field; inertia = 1e308 and denormals (5e-324) were accepted and emitted.
  const std::vector<std::pair<std::string, std::string>> positive = {
      {"mass", "mass = 4.38"}, {"length", "length = 0.4403"}, {"inertia", "inertia = 0.0739"}};
  for (const auto& entry : positive) {
    const auto& field = entry.first;
    const auto& line = entry.second;  // not bound: CAPTURE cannot capture a binding in C++17
    for (const char* value : {"1e308", "1.5e100", "5e-324", "2.2e-308", "9e-101"}) {
      CAPTURE(field);
      CAPTURE(value);
      expect_error(edit(kRightShank, line, field + " = " + value), "link[2]." + field,
                   "must be within [1e-100, 1e100]");
    }
  }
  expect_error(edit(kRightShank, "com = 0.1935", "com = 5e-324"), "link[2].com", "must be 0 or within [1e-100, 1e100]");
  expect_error(edit("[model]", "gravity = 9.81", "gravity = 1e308"), "model.gravity", "must be 0 or within");
  expect_error(edit("[model]", "gravity = 9.81", "gravity = 1e-120"), "model.gravity", "must be 0 or within");
  expect_error(add_after(kRightShank, "inertia = 0.0739", "joint_at = 5e-324"), "link[2].joint_at", "must be 0 or");
  expect_error(add_after(kRightShank, "inertia = 0.0739", "parent_at = 1e-300"), "link[2].parent_at", "must be 0 or");
  expect_error(add_after(kRightFoot, "ankle = \"right_ankle\"", "at = 5e-324"), "foot[0].at", "must be 0 or");
  expect_error(add_after(kRightShank, "inertia = 0.0739", "torque_limit = 1e300"), "link[2].torque_limit",
               "must be within");
  expect_error(add_after(kRightFoot, "ankle = \"right_ankle\"", "ankle_torque_limit = 5e-324"),
               "foot[0].ankle_torque_limit", "must be within");

  // The ends of the range are accepted, and so are zeros.
  CHECK_NOTHROW(parse_link_table(edit(kRightShank, "mass = 4.38", "mass = 1e-100").text, "ok.toml"));
  CHECK_NOTHROW(parse_link_table(edit(kRightShank, "inertia = 0.0739", "inertia = 1e100").text, "ok.toml"));
  CHECK_NOTHROW(parse_link_table(edit("[model]", "gravity = 9.81", "gravity = 0").text, "ok.toml"));

  // Products of bounded inputs. Two points of a link 2.5e-116 m apart with a mass of 1e-100 would
  // make mass × distance² subnormal.
  Bad tiny = edit(kRightShank, "length = 0.4403", "length = 1.0000000000000002e-100");
  tiny.text = edit(kRightShank, "com = 0.1935", "com = 1e-100", tiny.text).text;
  tiny.text = edit(kRightShank, "mass = 4.38", "mass = 1e-100", tiny.text).text;
  expect_error(tiny, "link[2].length", "from link[2].com: with link[2].mass = 1e-100 the kernels would hold mass");
  // 30 links of 1e100 kg and 1e100 m: Σm × l² = 3e301 overflows the constants' range.
  auto every = [](std::string text, const std::string& old, const std::string& repl) {
    for (size_t at = text.find(old); at != std::string::npos; at = text.find(old, at + repl.size()))
      text.replace(at, old.size(), repl);
    return text;
  };
  const std::string heavy = every(chain_table(30), "mass = 1.0", "mass = 1e100");
  expect_error(every(heavy, "length = 0.5", "length = 1e100"), header_line(chain_table(30), "name = \"l0\"") + 2,
               "link[0].length", "total mass × length² = 3e+301, above 2^1000");
  // ... and with 5e99 m links Σm × l² is fine but Σm × g × l = 1.5e301 is not.
  const std::string tall = every(every(heavy, "length = 0.5", "length = 5e99"), "gravity = 9.81", "gravity = 1e100");
  expect_error(tall, 3, "model.gravity", "total mass × gravity × length = 1.5e+301, above 2^1000");
}

TEST_CASE("link table: names that cannot become the generated code's identifiers") {
  // Regression: model name 'int' was accepted and made registry.h fail to compile.
  const std::string model = "name = \"leines2010\"";
  expect_error(edit("[model]", model, "name = \"int\""), "model.name",
               "'int' would be the C++ namespace 'int' of the generated code, which is a C++ keyword");
  expect_error(edit("[model]", model, "name = \"and_eq\""), "model.name", "is a C++ keyword");
  expect_error(edit("[model]", model, "name = \"a--b\""), "model.name", "namespace 'a__b'");
  expect_error(edit("[model]", model, "name = \"_Model\""), "model.name", "is reserved in C++");
  expect_error(edit("[model]", model, "name = \"std\""), "model.name", "a name the generated code refers to");
  expect_error(edit("[model]", model, "name = \"Model\""), "model.name", "a name the generated code refers to");
  expect_error(edit("[model]", model, "name = \"linux\""), "model.name", "a macro");
  expect_error(edit("[model]", model, "name = \"NAN\""), "model.name", "a macro");
  expect_error(edit("[model]", model, "name = \"M_PI\""), "model.name", "a macro");
  // Feet name support phases, <foot>_ssp; joints and ankles variants, <phase>_free_<joint>.
  expect_error(edit(kRightFoot, kRightFoot, "name = \"right_\""), "foot[0].name",
               "the name 'right__ssp' of the full model of foot 'right_' (line 62) is reserved in C++");
  expect_error(edit(kLeftFoot, kLeftFoot, "name = \"_Left\""), "foot[1].name", "'_Left_ssp'");
  expect_error(edit(kLeftFoot, kLeftFoot, "name = \"all\""), "foot[1].name", "bipedgen --phase all means both feet");
  std::string joint = base();  // the joint renamed everywhere, the feet's coordinates too
  for (size_t at = joint.find("\"right_knee\""); at != std::string::npos; at = joint.find("\"right_knee\"", at + 3))
    joint.insert(at + 1, "_");
  expect_error(joint, line_of(joint, "joint = \"_right_knee\""), "link[2].joint",
               "the name 'right_ssp_free__right_knee' of the free variant of joint '_right_knee' (line 34) in the "
               "right_ssp support phase is reserved");
  const Bad ankle = edit(kLeftFoot, "ankle = \"left_ankle\"", "ankle = \"left__ankle\"");
  expect_error(edit(kLeftFoot, "coordinates = [", "# coordinates = [", ankle.text).text, ankle.line, "foot[1].ankle",
               "the name 'left_ssp_free_left__ankle' of the free variant of joint 'left__ankle' (line 70) in the "
               "left_ssp support phase is reserved");
  // Names are at most 64 bytes (the file names made of them stay within 255).
  const std::string long_name(65, 'k');
  expect_error(edit(kRightShank, "joint = \"right_knee\"", "joint = \"" + long_name + "\""), "link[2].joint",
               "has 65 bytes; a name may have at most 64");
  expect_error(edit("[model]", model, "name = \"" + long_name + "\""), "model.name", "has 65 bytes");

  // Names that only look dangerous are fine: keywords as link names (strings in the code) and as
  // parts of longer identifiers, a model name that starts with a digit (the namespace gets "m_").
  std::string link = base();
  for (size_t at = link.find("\"left_shank\""); at != std::string::npos; at = link.find("\"left_shank\""))
    link.replace(at, 12, "\"int\"");
  LinkTable t = parse_link_table(link, "ok.toml");
  CHECK(t.links[4].name == "int");
  t = parse_link_table(edit("[model]", model, "name = \"2010-leines\"").text, "ok.toml");
  CHECK(cpp_identifier(t.name) == "m_2010_leines");
  t = parse_link_table(edit(kLeftFoot, kLeftFoot, "name = \"int\"").text, "ok.toml");
  CHECK(phase_name(t.feet[1].name) == "int_ssp");
}

TEST_CASE("link table: names of the default variants that clash") {
  // Regression: feet 'r' and 'r_ssp_free_k' with a joint 'k_ssp' made two variants
  // 'r_ssp_free_k_ssp', and bipedgen failed after writing 22 files and 24 temporaries.
  const std::string two_links =
      "[model]\nname = \"clash\"\ngravity = 9.81\n\n"
      "[[link]]\nname = \"a\"\nlength = 1.0\ncom = 0.5\nmass = 1.0\ninertia = 0.1\n\n"
      "[[link]]\nname = \"b\"\nparent = \"a\"\njoint = \"k\"\nlength = 1.0\ncom = 0.5\nmass = 1.0\ninertia = 0.1\n\n"
      "[[foot]]\nname = \"r\"\nlink = \"b\"\nankle = \"ra\"\n\n"
      "[[foot]]\nname = \"l\"\nlink = \"a\"\nankle = \"la\"\n";
  CHECK_NOTHROW(parse_link_table(two_links, "ok.toml"));
  Bad b = edit("joint = \"k\"", "joint = \"k\"", "joint = \"k_ssp\"", two_links);
  b = edit("name = \"l\"", "name = \"l\"", "name = \"r_ssp_free_k\"", b.text);
  expect_error(b, "foot[1].name",
               "the variant name 'r_ssp_free_k_ssp' of the full model of foot 'r_ssp_free_k' (line 27) is also the "
               "variant name of the free variant of joint 'k_ssp' (line 15) in the r_ssp support phase");
  // A joint whose name ends like another variant's: 'k' and 'k_passive' (the registry's array of
  // r_ssp_free_k's passive joints is r_ssp_free_k_passive).
  b = edit("ankle = \"ra\"", "ankle = \"ra\"", "ankle = \"k_passive\"", two_links);
  expect_error(b, "foot[0].ankle",
               "the variant name 'r_ssp_free_k_passive' of the free variant of joint 'k_passive' (line 24) in the "
               "r_ssp support phase is also the name of the registry's array of the passive joints of the free "
               "variant of joint 'k' (line 15) in the r_ssp support phase");
  // Feet whose names differ in case only give files that differ in case only.
  b = edit("name = \"l\"", "name = \"l\"", "name = \"R\"", two_links);
  expect_error(b, "foot[1].name",
               "the file 'R_ssp.h' of the full model of foot 'R' (line 27) and 'r_ssp.h', the file "
               "of the full model of foot 'r' (line 22), differ only in case");
}

TEST_CASE("link table: the trunk fall detection watches") {
  // Every shipped table is rooted at the torso, where the legs meet.
  for (const char* model : {"leines2010", "leines2010-anatomical", "five-link-walker"})
    CHECK(read_link_table(std::string(MODELS_DIR) + "/" + model + ".toml").trunk == "torso");
  // The left leg hung from the right thigh: both feet below one child of the root, so the root is
  // not where the legs meet and no trunk is derived.
  const Bad one_leg = edit(kLeftThigh, "parent = \"torso\"", "parent = \"right_thigh\"");
  CHECK(parse_link_table(one_leg.text, "t.toml").trunk.empty());
  // Named in [model], any link is the trunk; an unknown one is refused where it is named.
  const std::string named = edit("gravity = ", "gravity = ", "trunk = \"right_thigh\"\ngravity = ", one_leg.text).text;
  CHECK(parse_link_table(named, "t.toml").trunk == "right_thigh");
  const Bad unknown = edit("gravity = ", "gravity = ", "trunk = \"pelvis\"\ngravity = ");
  expect_error(unknown, "model.trunk", "unknown link 'pelvis'");
}
