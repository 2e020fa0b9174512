// `faults --checkpoint FILE [--checkpoint-every K] [--resume] [--stop-after-chunks N]`: a study
// stopped after some chunks and resumed prints the bytes of an uninterrupted run and walks only the
// scenarios the checkpoint lacks; checkpoints of other inputs, of another shard, and files that are
// not checkpoints are refused with the reason (exit 2).
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/cli/cli_run.h"

using cli_test::has;
using cli_test::read_text;
using cli_test::run;
using cli_test::run_all;
using cli_test::run_split;
using cli_test::work_path;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Small, as the shard tests: 7 scenarios of 2 steps with every strategy.
const std::string kStudy = "faults --scenarios 7 --seed 5 --steps 2";

}  // namespace

TEST_CASE("faults --checkpoint: stopped after 2 chunks and resumed, the bytes of an uninterrupted run") {
  const auto whole = run(kStudy + " --json");
  REQUIRE(whole.status == 0);
  const std::string ck = work_path("ck.json");
  fs::remove(ck);
  // Chunks of 2 scenarios: stopped after 2, the checkpoint holds scenarios 0–3.
  const auto stopped =
      run_split(kStudy + " --json --threads 2 --checkpoint " + ck + " --checkpoint-every 2 --stop-after-chunks 2");
  CHECK(stopped.status == 130);
  CHECK(stopped.out.empty());
  CHECK(has(stopped.err, "stopped after 2 chunks"));
  CHECK(has(stopped.err, "--resume"));
  const json doc = json::parse(read_text(ck));
  CHECK(doc["format"] == "bipedlqr faults checkpoint");
  CHECK(doc["range"] == json{0, 4});
  CHECK(doc["study_range"] == json{0, 7});
  REQUIRE(doc["outcomes"].size() == 4);
  CHECK(doc["outcomes"][3]["index"] == 3);
  CHECK(doc["inputs"]["seed"] == 5);

  for (const char* threads : {"1", "3"}) {
    CAPTURE(threads);
    // From a copy: a resumed run rewrites its checkpoint.
    const std::string copy = work_path(std::string("ck-") + threads + ".json");
    fs::copy_file(ck, copy, fs::copy_options::overwrite_existing);
    const auto resumed =
        run_split(kStudy + " --json --resume --checkpoint-every 2 --threads " + threads + " --checkpoint " + copy);
    REQUIRE(resumed.status == 0);
    CHECK(resumed.out == whole.out);
    CHECK(has(resumed.err, "4 of 7 scenarios resumed from " + copy + ", 3 to run now"));
    CHECK(has(resumed.err, "3 scenarios walked by this run"));
    // Its checkpoint now holds the whole study: resumed again, nothing is walked.
    CHECK(json::parse(read_text(copy))["outcomes"].size() == 7);
    const auto again = run_split(kStudy + " --json --resume --checkpoint " + copy);
    REQUIRE(again.status == 0);
    CHECK(again.out == whole.out);
    CHECK(has(again.err, "7 of 7 scenarios resumed from " + copy + ", 0 to run now"));
    CHECK(has(again.err, "0 scenarios walked by this run"));
  }
  // A run with --checkpoint (the default chunks: one scenario each here) prints the same bytes.
  const std::string fresh = work_path("fresh.json");
  fs::remove(fresh);
  const auto with = run_split(kStudy + " --json --checkpoint " + fresh);
  REQUIRE(with.status == 0);
  CHECK(with.out == whole.out);
  CHECK(has(with.err, "0 of 7 scenarios resumed from " + fresh + ", 7 to run now"));
  CHECK(has(with.err, "7 scenarios walked by this run"));
  CHECK(json::parse(read_text(fresh))["outcomes"].size() == 7);
  // --resume without a checkpoint yet starts afresh, and says so.
  const std::string none = work_path("none-yet.json");
  fs::remove(none);
  const auto afresh = run_split(kStudy + " --json --resume --checkpoint " + none);
  REQUIRE(afresh.status == 0);
  CHECK(afresh.out == whole.out);
  CHECK(has(afresh.err, "no checkpoint " + none + " yet: starting afresh"));
  CHECK(fs::exists(none));
}

TEST_CASE("faults --checkpoint --shard: a shard stopped and resumed walks its own range only") {
  const std::string plain = work_path("plain-shard.json"), out = work_path("resumed-shard.json"),
                    ck = work_path("shard-ck.json");
  fs::remove(out), fs::remove(ck);
  REQUIRE(run(kStudy + " --shard 2/3 --shard-out " + plain).status == 0);
  // Shard 2/3 of 7 is scenarios [2, 4): one chunk of one, then stopped.
  const auto stopped = run_split(kStudy + " --shard 2/3 --shard-out " + out + " --checkpoint " + ck +
                                 " --checkpoint-every 1 --stop-after-chunks 1");
  CHECK(stopped.status == 130);
  CHECK(!fs::exists(out));
  CHECK(json::parse(read_text(ck))["range"] == json{2, 3});
  // Another shard's command refuses this checkpoint.
  const auto other = run_split(kStudy + " --shard 1/3 --shard-out " + out + " --resume --checkpoint " + ck);
  CHECK(other.status == 2);
  CHECK(has(other.err, ck));
  CHECK(has(other.err, "this command walks [0, 2)"));
  CHECK(!fs::exists(out));
  const auto resumed = run_split(kStudy + " --shard 2/3 --shard-out " + out + " --resume --checkpoint " + ck);
  REQUIRE(resumed.status == 0);
  CHECK(has(resumed.err, "1 of 2 scenarios resumed from " + ck + ", 1 to run now"));
  CHECK(has(resumed.err, "1 scenarios walked by this run"));
  const json a = json::parse(read_text(plain)), b = json::parse(read_text(out));
  for (const char* key : {"inputs", "range", "joints", "mjls", "outcomes", "shard"}) {
    CAPTURE(key);
    CHECK(a[key] == b[key]);
  }
}

TEST_CASE("faults --resume: checkpoints of other inputs and files that are not checkpoints are refused") {
  const std::string seed6 = work_path("seed6-ck.json");
  fs::remove(seed6);
  REQUIRE(run("faults --scenarios 7 --seed 6 --steps 2 --checkpoint " + seed6 +
              " --checkpoint-every 3 --stop-after-chunks 1")
              .status == 130);
  const auto r = run_all(kStudy + " --json --resume --checkpoint " + seed6);
  CHECK(r.status == 2);
  CHECK(has(r.out, seed6));
  CHECK(has(r.out, "inputs.seed differs (6 in the file, 5 in this command)"));
  const auto steps = run_all("faults --scenarios 7 --seed 6 --steps 3 --json --resume --checkpoint " + seed6);
  CHECK(steps.status == 2);
  CHECK(has(steps.out, "inputs.walk.steps differs"));

  const std::string not_json = cli_test::write_temp("not-ck.json", "walk: 3\n");
  const std::string shard = work_path("a-shard.json");
  REQUIRE(run(kStudy + " --shard 1/3 --shard-out " + shard).status == 0);
  const std::string not_mine = cli_test::write_temp("other-ck.json", "{\"format\": \"bipedlqr faults checkpoint\"}\n");
  for (const std::string& file : {not_json, shard}) {
    CAPTURE(file);
    const auto bad = run_all(kStudy + " --json --resume --checkpoint " + file);
    CHECK(bad.status == 2);
    CHECK(has(bad.out, file));
    CHECK(has(bad.out, "not a checkpoint file"));
  }
  const auto version = run_all(kStudy + " --json --resume --checkpoint " + not_mine);
  CHECK(version.status == 2);
  CHECK(has(version.out, "checkpoint format version"));
  for (const char* option : {"--resume", "--checkpoint-every 2", "--stop-after-chunks 1"}) {
    CAPTURE(option);
    const auto alone = run_all(kStudy + " " + option);
    CHECK(alone.status == 2);
    CHECK(has(alone.out, "give --checkpoint FILE"));
  }
}
