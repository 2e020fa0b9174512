// `sweep|tune --shard i/N --shard-out FILE` and `merge FILE…`: the shards of a sweep or a tuning run
// merge, in any order, into what the unsharded command prints (--json but for the wall times, the
// text report) and writes (sweep's --csv and --svg, tune's --history, --svg and --out); missing,
// repeated and foreign shards, a mix of kinds and bad --shard values are refused with the reason
// (exit 2).
#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/cli/cli_run.h"

using cli_test::read_text;
using cli_test::run;
using cli_test::run_all;
using cli_test::without_wall_time;
using cli_test::without_wall_times;
using cli_test::work_path;
using cli_test::write_shard;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Five γ in three shards of 1, 2 and 2; two of them fall.
const std::string kSweep = "sweep --gammas 1e-7,1e-6,1e-5,1e-3,1e-1";

// Five starts of 12 evaluations in three shards of 1, 2 and 2 starts (0.1 s each).
const std::string kTuneOptions = "tune --quiet --starts 5 --max-evals 12", kTune = kTuneOptions + " --threads 1";

// Every file under `mine` has the same bytes under `theirs` (and there are `at_least` of them).
void same_files(const fs::path& mine, const fs::path& theirs, std::size_t at_least) {
  std::size_t compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(mine)) {
    if (!entry.is_regular_file() || entry.path().filename() == ".bipedlqr-output") continue;
    const fs::path rel = fs::relative(entry.path(), mine);
    CHECK_MESSAGE(read_text(entry.path().string()) == read_text((theirs / rel).string()), rel.string());
    ++compared;
  }
  CHECK(compared >= at_least);
}

// Runs `args` and checks it exits 2 with every one of `reasons` in its output.
void refused(const std::string& args, const std::vector<std::string>& reasons) {
  CAPTURE(args);
  const auto r = run_all(args);
  CHECK(r.status == 2);
  for (const std::string& reason : reasons) CHECK_MESSAGE(r.out.find(reason) != std::string::npos, reason);
}

}  // namespace

TEST_CASE("sweep --shard: three shards merge, in any order, into the sweep's JSON, table and files") {
  const auto whole = run(kSweep + " --json");
  REQUIRE(whole.status == 0);
  const std::string a = write_shard(kSweep, 1, 3, "sa.json"), b = write_shard(kSweep, 2, 3, "sb.json"),
                    c = write_shard(kSweep, 3, 3, "sc.json");
  for (const std::string& files : {a + " " + b + " " + c, c + " " + a + " " + b, b + " " + c + " " + a}) {
    CAPTURE(files);
    const auto merged = run("merge " + files + " --json");
    REQUIRE(merged.status == 0);
    CHECK(without_wall_times(merged.out) == without_wall_times(whole.out));
  }
  // The shard: its block of the 5 γ (⌊(i−1)·5/3⌋ …), its inputs, its runs with their files.
  const json s = json::parse(read_text(b));
  CHECK(s["format"] == "bipedlqr sweep shard");
  CHECK(s["format_version"] == 1);
  CHECK(s["shard"] == json{{"index", 2}, {"count", 3}, {"begin", 1}, {"end", 3}});
  CHECK(s["inputs"]["gammas"] == json{1e-7, 1e-6, 1e-5, 1e-3, 1e-1});
  CHECK(s["inputs"]["experiment"]["model"] == "leines2010");
  CHECK(!s["inputs"]["experiment"].contains("gamma"));
  CHECK(s["inputs"].contains("bipedlqr_version"));
  CHECK(s["inputs"].contains("model_hash"));
  REQUIRE(s["runs"].size() == 2);
  CHECK(s["runs"][0]["summary"]["inputs"]["gamma"] == 1e-6);
  // The text table and every file of the unsharded sweep.
  const auto text = run(kSweep);
  REQUIRE(text.status == 0);
  CHECK(run("merge " + c + " " + b + " " + a).out == text.out);
  const fs::path mine = work_path("sweep-whole"), theirs = work_path("sweep-merged");
  fs::remove_all(mine), fs::remove_all(theirs);
  REQUIRE(run(kSweep + " --csv " + (mine / "csv").string() + " --svg " + (mine / "svg").string()).status == 0);
  const auto files = run("merge " + b + " " + a + " " + c + " --csv " + (theirs / "csv").string() + " --svg " +
                         (theirs / "svg").string());
  REQUIRE(files.status == 0);
  CHECK(files.out == text.out);
  same_files(mine, theirs, 5 * 4);  // a CSV and three figures per γ
}

TEST_CASE("merge of sweep shards: missing, repeated, foreign and mixed shards are refused") {
  const std::string a = write_shard(kSweep, 1, 3, "r1.json"), b = write_shard(kSweep, 2, 3, "r2.json"),
                    c = write_shard(kSweep, 3, 3, "r3.json");
  const std::string other_gamma = write_shard("sweep --gammas 1e-7,1e-6,1e-4,1e-3,1e-1", 2, 3, "other-gamma.json");
  const std::string rk4 = write_shard(kSweep + " --integrator rk4", 3, 3, "rk4.json");
  const std::string of2 = write_shard(kSweep, 2, 2, "of2.json");
  const std::string faults = write_shard("faults --scenarios 3 --steps 1 --strategies none", 2, 3, "faults.json");
  refused("merge " + a + " " + c + " --json", {"shard 2 of 3 missing"});
  refused("merge " + b + " --json", {"shards 1, 3 of 3 missing"});
  refused("merge " + a + " " + b + " " + c + " " + c, {"shard 3/3 given twice", c});
  refused("merge " + a + " " + other_gamma + " " + c,
          {other_gamma, "not a shard of the same sweep", "inputs.gammas[2] differs", "1e-05 against 0.0001"});
  refused("merge " + a + " " + b + " " + rk4, {rk4, "inputs.experiment.integrator.kind differs"});
  refused("merge " + a + " " + of2 + " " + c, {of2, "different N"});
  refused("merge " + a + " " + faults + " " + c, {faults, "a faults shard", a, "a sweep shard"});
  refused("merge " + faults + " " + b, {b, "a sweep shard", faults, "a faults shard"});
  refused("merge " + a + " " + b + " " + c + " --history " + work_path("h.csv"),
          {"--history", "not an output of sweep shards"});
}

TEST_CASE("sweep --shard: bad values and combinations exit 2 with the reason") {
  const std::string out = " --shard-out " + work_path("bad.json");
  fs::remove(work_path("bad.json"));
  cli_test::check_refusals(kSweep, {
                                       {"--shard 0/3" + out, "i runs from 1 to N"},
                                       {"--shard 4/3" + out, "i runs from 1 to N"},
                                       {"--shard 1/6" + out, "more shards than the 5 γ values"},
                                       {"--shard 2" + out, "is not i/N"},
                                       {"--shard 1/3", "--shard-out"},
                                       {"--shard 1/3 --json" + out, "merge"},
                                       {"--shard 1/3 --csv " + work_path("csvs") + out, "merge"},
                                       {"--shard 1/3 --svg " + work_path("svgs") + out, "merge"},
                                   });
  CHECK(!fs::exists(work_path("bad.json")));
}

TEST_CASE("tune --shard: three shards merge, in any order, into tune's JSON, report, history and plot") {
  const std::string history = work_path("history-whole.csv"), svg = work_path("convergence-whole.svg");
  const auto whole = run(kTune + " --json --history " + history + " --svg " + svg);
  REQUIRE(whole.status == 0);
  const std::string a = write_shard(kTune, 1, 3, "ta.json"), b = write_shard(kTune, 2, 3, "tb.json"),
                    c = write_shard(kTuneOptions + " --threads 2", 3, 3, "tc.json");
  for (const std::string& files : {a + " " + b + " " + c, c + " " + a + " " + b, b + " " + c + " " + a}) {
    CAPTURE(files);
    const std::string merged_history = work_path("history-merged.csv"), merged_svg = work_path("convergence.svg");
    fs::remove(merged_history), fs::remove(merged_svg);
    const auto merged = run("merge " + files + " --json --history " + merged_history + " --svg " + merged_svg);
    REQUIRE(merged.status == 0);
    CHECK(without_wall_time(merged.out) == without_wall_time(whole.out));
    CHECK(read_text(merged_history) == read_text(history));
    CHECK(read_text(merged_svg) == read_text(svg));
  }
  // The shard: its block of the 5 starts, its inputs (no threads: shard 3 ran on 2), its options as
  // given, the starts.
  const json s = json::parse(read_text(b));
  CHECK(s["format"] == "bipedlqr tune shard");
  CHECK(s["shard"] == json{{"index", 2}, {"count", 3}, {"begin", 1}, {"end", 3}});
  CHECK(s["inputs"]["max_evals"] == 12);
  CHECK(!s["inputs"].contains("threads"));
  CHECK(s["inputs"]["model_hashes"].contains("leines2010"));
  CHECK(s["options"]["starts"] == 5);
  REQUIRE(s["starts"].size() == 2);
  CHECK(s["starts"][0]["start"] == 1);
  // The text report (but its time, the shards' summed) and --out's files.
  const auto text = run(kTune);
  REQUIRE(text.status == 0);
  const auto merged_text = run("merge " + c + " " + b + " " + a);
  REQUIRE(merged_text.status == 0);
  const auto from_second_line = [](const std::string& t) { return t.substr(t.find('\n')); };
  CHECK(from_second_line(merged_text.out) == from_second_line(text.out));
  CHECK(merged_text.out.find("60 evaluations in") != std::string::npos);
  const fs::path out = work_path("tune-merged");
  fs::remove_all(out);
  REQUIRE(run("merge " + a + " " + b + " " + c + " --out " + out.string()).status == 0);
  CHECK(read_text((out / "history.csv").string()) == read_text(history));
  CHECK(without_wall_time(read_text((out / "tune.json").string())) == without_wall_time(whole.out));
}

TEST_CASE("tune --shard with DE: the shards' starts, each a whole DE run, merge into the unsharded result") {
  const std::string de = "tune --quiet --algorithm DE --population 5 --starts 3 --max-evals 12 --threads 1";
  const auto whole = run(de + " --json");
  REQUIRE(whole.status == 0);
  const std::string a = write_shard(de, 1, 2, "de-a.json"), b = write_shard(de, 2, 2, "de-b.json");
  const auto merged = run("merge " + b + " " + a + " --json");
  REQUIRE(merged.status == 0);
  CHECK(without_wall_time(merged.out) == without_wall_time(whole.out));
  const json doc = json::parse(whole.out);
  CHECK(doc["evaluations"] == 36);
  CHECK(doc["inputs"]["population"] == 5);
  // The DE options are the shards' too: another population is another run.
  const std::string other =
      write_shard("tune --quiet --algorithm DE --population 6 --starts 3 --max-evals 12", 2, 2, "de-other.json");
  refused("merge " + a + " " + other, {"population"});
}

TEST_CASE("merge of tune shards: missing, repeated, foreign and mixed shards are refused") {
  const std::string a = write_shard(kTune, 1, 3, "u1.json"), b = write_shard(kTune, 2, 3, "u2.json"),
                    c = write_shard(kTune, 3, 3, "u3.json");
  const std::string evals = write_shard("tune --quiet --starts 5 --max-evals 13 --threads 1", 2, 3, "evals.json");
  const std::string of4 = write_shard(kTune, 2, 4, "of4.json");
  const std::string sweep = write_shard(kSweep, 2, 3, "sweep.json");
  refused("merge " + c + " " + a, {"shard 2 of 3 missing"});
  refused("merge " + a + " " + b + " " + a + " " + c, {"shard 1/3 given twice", a});
  refused("merge " + a + " " + evals + " " + c,
          {evals, "not a shard of the same tuning run", "inputs.max_evals differs (12 against 13)"});
  refused("merge " + a + " " + of4 + " " + c, {of4, "different N"});
  refused("merge " + a + " " + sweep + " " + c, {sweep, "a sweep shard", a, "a tune shard"});
  refused("merge " + a + " " + b + " " + c + " --csv " + work_path("csvs"), {"--csv", "not an output of tune shards"});
  // Shards of another build: merge rebuilds the problem here and finds other inputs.
  std::string files;
  for (const std::string& path : {a, b, c}) {
    json doc = json::parse(read_text(path));
    doc["inputs"]["bipedlqr_version"] = "0.0.1";
    files += " " + cli_test::write_temp("old-" + fs::path(path).filename().string(), doc.dump());
  }
  refused("merge" + files, {"another tuning run here", "inputs.bipedlqr_version differs", "\"0.0.1\" in the shards"});
}

TEST_CASE("tune --shard: bad values and combinations exit 2 with the reason") {
  const std::string out = " --shard-out " + work_path("bad-tune.json");
  fs::remove(work_path("bad-tune.json"));
  cli_test::check_refusals(kTune, {
                                      {"--shard 4/3" + out, "i runs from 1 to N"},
                                      {"--shard 1/6" + out, "more shards than the 5 starts"},
                                      {"--shard 1/3", "--shard-out"},
                                      {"--shard 1/3 --json" + out, "merge"},
                                      {"--shard 1/3 --history " + work_path("h.csv") + out, "merge"},
                                      {"--shard 1/3 --out " + work_path("dir") + out, "merge"},
                                  });
  CHECK(!fs::exists(work_path("bad-tune.json")));
}
