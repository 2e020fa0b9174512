// `faults|sweep|tune --mpi` under mpirun on this machine (loopback and shared memory only): the
// bytes one process prints, for 2 and 3 ranks (3 oversubscribed on 2 cores); a study stopped under
// MPI and resumed; a lost rank, which fails the run with what was done kept in the checkpoint; an
// error reported once. MPIEXEC comes from CMake; as root, Open MPI needs --allow-run-as-root.
#include <unistd.h>

#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "tests/cli/cli_run.h"

using cli_test::has;
using cli_test::read_text;
using cli_test::run_split;
using cli_test::run_split_shell;
using cli_test::without_wall_time;
using cli_test::without_wall_times;
using cli_test::work_path;
namespace fs = std::filesystem;

namespace {

// Bounded: a hang fails the test case instead of the whole suite's time.
std::string mpirun(int ranks) {
  return std::string("timeout -k 5 120 ") + MPIEXEC + (geteuid() == 0 ? " --allow-run-as-root" : "") +
         " --oversubscribe -np " + std::to_string(ranks) + " " + BIPEDLQR_EXE + " ";
}

cli_test::Split run_mpi(int ranks, const std::string& args) { return run_split_shell(mpirun(ranks) + args); }

const std::string kStudy = "faults --scenarios 9 --seed 3 --steps 2";

}  // namespace

TEST_CASE("faults --mpi: the bytes of one process on 2 and 3 ranks, whatever the threads") {
  const auto one = run_split(kStudy + " --json --threads 2");
  REQUIRE(one.status == 0);
  for (const auto& job : {std::pair{2, "1"}, std::pair{3, "1"}, std::pair{2, "2"}}) {
    const int ranks = job.first;
    const std::string threads = job.second;
    CAPTURE(ranks);
    const auto r = run_mpi(ranks, kStudy + " --json --mpi --threads " + threads);
    REQUIRE_MESSAGE(r.status == 0, r.err);
    CHECK(r.out == one.out);
    // Rank 0's summary: every rank was handed chunks.
    CHECK(has(r.err, std::to_string(ranks) + " ranks, chunks run by rank"));
    CHECK(has(r.err, "9 scenarios walked by this run"));
  }
  // The text report names the job.
  const auto text = run_mpi(2, kStudy + " --mpi");
  REQUIRE(text.status == 0);
  CHECK(has(text.out, "2 MPI ranks"));
  // A shard walked over MPI is the shard one process writes.
  const std::string shard_mpi = work_path("mpi-shard.json"), shard_one = work_path("one-shard.json");
  REQUIRE(run_mpi(3, kStudy + " --mpi --shard 2/3 --shard-out " + shard_mpi).status == 0);
  REQUIRE(run_split(kStudy + " --shard 2/3 --shard-out " + shard_one).status == 0);
  const auto strip_timings = [](const std::string& path) {
    nlohmann::json j = nlohmann::json::parse(read_text(path));
    j.erase("timings");
    return j.dump();
  };
  CHECK(strip_timings(shard_mpi) == strip_timings(shard_one));
}

TEST_CASE("faults --mpi: stopped after chunks, resumed on other ranks, equals an uninterrupted run") {
  const auto whole = run_split(kStudy + " --json");
  REQUIRE(whole.status == 0);
  const std::string ck = work_path("mpi-checkpoint.json");
  fs::remove(ck);
  const auto stopped =
      run_mpi(2, kStudy + " --json --mpi --checkpoint " + ck + " --checkpoint-every 2 --stop-after-chunks 2");
  CHECK(stopped.status == 130);
  CHECK(stopped.out.empty());  // never a partial study on stdout
  CHECK(has(stopped.err, "stopped after 2 chunks; 4 of the scenarios [0, 9) are done"));
  REQUIRE(fs::exists(ck));
  CHECK(nlohmann::json::parse(read_text(ck))["outcomes"].size() == 4);
  // Resumed on 3 ranks: only the 5 scenarios left are walked.
  const auto resumed = run_mpi(3, kStudy + " --json --mpi --resume --checkpoint " + ck + " --checkpoint-every 2");
  REQUIRE_MESSAGE(resumed.status == 0, resumed.err);
  CHECK(resumed.out == whole.out);
  CHECK(has(resumed.err, "4 of 9 scenarios resumed"));
  CHECK(has(resumed.err, "5 scenarios walked by this run"));
  // A checkpoint written under MPI resumes without it, and the other way round.
  fs::remove(ck);
  REQUIRE(run_split(kStudy + " --checkpoint " + ck + " --checkpoint-every 3 --stop-after-chunks 1").status == 130);
  const auto mixed = run_mpi(2, kStudy + " --json --mpi --resume --checkpoint " + ck + " --checkpoint-every 3");
  REQUIRE(mixed.status == 0);
  CHECK(mixed.out == whole.out);
  CHECK(has(mixed.err, "6 scenarios walked by this run"));
}

TEST_CASE("faults --mpi: a checkpoint refused, one that holds every scenario, a stop at the last chunk") {
  const auto whole = run_split(kStudy + " --json");
  REQUIRE(whole.status == 0);
  const std::string ck = work_path("mpi-edge-checkpoint.json");
  fs::remove(ck);
  REQUIRE(run_split(kStudy + " --checkpoint " + ck + " --checkpoint-every 3").status == 0);  // all 9 in it
  // Another study's checkpoint: refused once, by rank 0, on every rank (no rank left waiting).
  const auto refused = run_mpi(2, kStudy + " --time-bins 4 --json --mpi --resume --checkpoint " + ck);
  CHECK(refused.status == 2);
  CHECK(refused.out.empty());
  CHECK(has(refused.err, "inputs.time_bins differs"));
  // Nothing left to walk: the study, at once, on every rank count.
  for (int ranks : {1, 3}) {
    CAPTURE(ranks);
    const auto done = run_mpi(ranks, kStudy + " --json --mpi --resume --checkpoint-every 3 --checkpoint " + ck);
    REQUIRE_MESSAGE(done.status == 0, done.err);
    CHECK(done.out == whole.out);
    CHECK(has(done.err, "0 scenarios walked by this run"));
  }
  // --stop-after-chunks at the last chunk: the run is done, not stopped.
  fs::remove(ck);
  const auto last =
      run_mpi(2, kStudy + " --json --mpi --checkpoint " + ck + " --checkpoint-every 3 --stop-after-chunks 3");
  CHECK(last.status == 0);
  CHECK(last.out == whole.out);
}

TEST_CASE("faults --mpi: a lost rank fails the run, naming it; the chunks done are kept and resumed") {
  const auto whole = run_split(kStudy + " --json");
  REQUIRE(whole.status == 0);
  const std::string ck = work_path("mpi-lost-checkpoint.json");
  fs::remove(ck);
  const auto lost =
      run_mpi(3, kStudy + " --json --mpi --mpi-test-lose-rank 1 --checkpoint " + ck + " --checkpoint-every 1");
  CHECK(lost.status != 0);
  CHECK(lost.out.empty());         // never a silently partial result
  CHECK(has(lost.err, "rank 1"));  // mpirun's message names the lost rank
  // Rank 0's own account ("interrupted …; N of the scenarios are done and in FILE") is printed when
  // mpirun leaves it the time to: not asserted. What it had is in the checkpoint, written after
  // every chunk.
  REQUIRE(fs::exists(ck));
  const std::size_t kept = nlohmann::json::parse(read_text(ck))["outcomes"].size();
  CHECK(kept < 9);
  const auto resumed = run_split(kStudy + " --json --resume --checkpoint " + ck + " --checkpoint-every 1");
  REQUIRE(resumed.status == 0);
  CHECK(resumed.out == whole.out);
  CHECK(has(resumed.err, std::to_string(9 - kept) + " scenarios walked by this run"));
}

TEST_CASE("--mpi: an error (and --help) is printed once, by rank 0, with the exit status of one process") {
  const auto bad = run_mpi(2, "faults --scenarios 0 --mpi --json");
  CHECK(bad.status == 2);
  CHECK(bad.out.empty());
  const std::string needle = "bipedlqr: ";
  std::size_t count = 0;
  for (std::size_t at = bad.err.find(needle); at != std::string::npos; at = bad.err.find(needle, at + 1)) ++count;
  CHECK(count == 1);
  const auto no_rank = run_mpi(2, kStudy + " --mpi --mpi-test-lose-rank 4");
  CHECK(no_rank.status == 2);
  CHECK(has(no_rank.err, "no rank 4 in a job of 2"));
  CHECK(run_split(kStudy + " --mpi-test-lose-rank 1").status == 2);  // only with --mpi
  // --help too: rank 0's only.
  const auto help = run_mpi(3, "tune --mpi --help");
  CHECK(help.status == 0);
  std::size_t usages = 0;
  for (std::size_t at = help.out.find("Usage:"); at != std::string::npos; at = help.out.find("Usage:", at + 1))
    ++usages;
  CHECK(usages == 1);
}

TEST_CASE("sweep --mpi: one process's rows, text and files on 2 and 3 ranks") {
  const std::string sweep = "sweep --gammas 1e-7,1e-6,1e-5,1e-3,1e-1";
  const auto one = run_split(sweep + " --json");
  REQUIRE(one.status == 0);
  for (int ranks : {2, 3}) {
    CAPTURE(ranks);
    const auto r = run_mpi(ranks, sweep + " --json --mpi");
    REQUIRE_MESSAGE(r.status == 0, r.err);
    CHECK(without_wall_times(r.out) == without_wall_times(one.out));
    CHECK(has(r.err, std::to_string(ranks) + " ranks, chunks run by rank"));
  }
  // The text table and every file, written by rank 0 alone.
  const std::string mine = work_path("sweep-one"), theirs = work_path("sweep-mpi");
  fs::remove_all(mine), fs::remove_all(theirs);
  const std::string files = " --gammas 1e-7,1e-5,1e-3 --csv ";
  const auto text_one = run_split("sweep" + files + mine + "/csv --svg " + mine + "/svg");
  const auto text_mpi = run_mpi(3, "sweep --mpi" + files + theirs + "/csv --svg " + theirs + "/svg");
  REQUIRE(text_one.status == 0);
  REQUIRE(text_mpi.status == 0);
  CHECK(text_mpi.out == text_one.out);
  std::size_t compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(mine)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), mine);
    CHECK_MESSAGE(read_text(entry.path().string()) == read_text((fs::path(theirs) / rel).string()), rel.string());
    ++compared;
  }
  CHECK(compared >= 3 * 4);  // a CSV and three figures per γ
  // A γ that fails: the rows before it, then the refusal, as one process prints them.
  const std::string failing = "sweep --gammas 1e-7,1e-5,1e-3,1e20";
  const auto failed_one = run_split(failing);
  CHECK(failed_one.status == 3);
  for (int ranks : {2, 3}) {
    CAPTURE(ranks);
    const auto failed = run_mpi(ranks, failing + " --mpi");
    CHECK(failed.status == failed_one.status);
    CHECK(failed.out == failed_one.out);
  }
}

TEST_CASE("tune --mpi: the starts on 2 and 3 ranks give one process's best point and history") {
  for (const std::string algorithm : {"LN_BOBYQA", "GN_CRS2_LM"}) {
    CAPTURE(algorithm);
    const std::string tune = "tune --quiet --json --starts 5 --max-evals 12 --threads 1 --algorithm " + algorithm;
    const std::string history_one = work_path("history-one.csv"), history_mpi = work_path("history-mpi.csv");
    const auto one = run_split(tune + " --history " + history_one);
    REQUIRE(one.status == 0);
    for (int ranks : {2, 3}) {
      CAPTURE(ranks);
      const auto r = run_mpi(ranks, tune + " --mpi --history " + history_mpi);
      REQUIRE_MESSAGE(r.status == 0, r.err);
      CHECK(without_wall_time(r.out) == without_wall_time(one.out));
      CHECK(read_text(history_mpi) == read_text(history_one));
    }
  }
  // Without --quiet rank 0 reports the starts done and what each rank ran.
  const auto loud = run_mpi(2, "tune --starts 4 --max-evals 8 --threads 1 --mpi");
  REQUIRE(loud.status == 0);
  CHECK(has(loud.err, "tune: 4/4 chunks, 4/4 starts"));
  CHECK(has(loud.err, "2 ranks, chunks run by rank"));
  CHECK(has(loud.out, "best weights"));
}

TEST_CASE("tune --mpi with DE: each generation over 2 and 3 ranks gives one process's best point and history") {
  // One start: what the ranks share is its generations, not starts.
  const std::string tune = "tune --json --algorithm DE --population 6 --max-evals 20 --seed 4";
  const std::string history_one = work_path("de-history-one.csv"), history_mpi = work_path("de-history-mpi.csv");
  const auto one = run_split(tune + " --quiet --threads 1 --history " + history_one);
  REQUIRE(one.status == 0);
  CHECK(has(one.out, "DE/rand/1/bin (population 6"));
  for (int ranks : {2, 3}) {
    CAPTURE(ranks);
    const auto r = run_mpi(ranks, tune + " --threads 1 --mpi --history " + history_mpi);
    REQUIRE_MESSAGE(r.status == 0, r.err);
    CHECK(without_wall_time(r.out) == without_wall_time(one.out));
    CHECK(read_text(history_mpi) == read_text(history_one));
    // Every rank evaluated some of the generations' points.
    const std::string key = "chunks run by rank: ";
    const auto at = r.err.find(key);
    REQUIRE_MESSAGE(at != std::string::npos, r.err);
    std::string counts = r.err.substr(at + key.size());
    counts = counts.substr(0, counts.find(';'));
    CAPTURE(counts);
    int listed = 0;
    for (std::size_t b = 0; b < counts.size();) {
      const std::size_t e = std::min(counts.find(',', b), counts.size());
      CHECK(std::stoi(counts.substr(b, e - b)) >= 1);
      ++listed, b = e + 2;
    }
    CHECK(listed == ranks);
  }
}
