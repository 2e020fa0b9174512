// The work farm on the ranks of this job (ctest starts it under mpiexec -np 3, oversubscribed):
// results pass on in chunk order whatever rank ran them and when; every rank is handed chunks; an
// error in a chunk reaches rank 0 with its type and stops the farm without losing a rank; on_result
// returning false stops it; MpiSession::agree stops every rank on one rank's error; farm rounds
// carry rank 0's input of each round to every rank, survive a failed round and end on rank 0's word. Every rank runs
// every test case (the farm needs them all); rank 0 checks what it sees.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/distributed/farm_rounds.h"
#include "runtime/distributed/mpi_session.h"
#include "runtime/distributed/work_farm.h"

using namespace bipedlqr;
using namespace bipedlqr::distributed;

namespace {

std::optional<MpiSession> g_session;

// Items [b, e) as text; a slower rank 1 (its chunks take longer: results arrive out of order).
std::string items_text(int b, int e) {
  if (g_session->rank() == 1) std::this_thread::sleep_for(std::chrono::milliseconds(15));
  std::string t;
  for (int i = b; i < e; ++i) t += std::to_string(i) + ",";
  return t;
}

}  // namespace

TEST_CASE("work farm: results in chunk order, every rank used, the items tiled") {
  FarmOptions o;
  o.begin = 3, o.end = 50, o.chunk = 4;
  o.run = items_text;
  std::string all;
  std::vector<int> order;
  o.on_result = [&](int c, int b, int e, std::string&& text) {
    order.push_back(c);
    CHECK(text == items_text(b, e));
    all += text;
    return true;
  };
  const FarmReport r = run_farm(*g_session, o);
  if (!g_session->root()) return;
  CHECK(r.chunks == 12);
  CHECK(r.chunks_done == 12);
  CHECK_FALSE(r.stopped);
  CHECK(r.items_returned == 47);
  CHECK(all == items_text(3, 50));
  for (std::size_t k = 0; k < order.size(); ++k) CHECK(order[k] == static_cast<int>(k));
  REQUIRE(r.chunks_by_rank.size() == static_cast<std::size_t>(g_session->size()));
  int handed = 0;
  for (int n : r.chunks_by_rank) {
    CHECK(n >= 1);
    handed += n;
  }
  CHECK(handed == 12);
  CHECK(r.unfinished.empty());
}

TEST_CASE("work farm: a chunk's error reaches rank 0 with its type; the ranks go on to the next farm") {
  FarmOptions o;
  o.begin = 0, o.end = 30, o.chunk = 2;
  o.run = [](int b, int e) {
    if (b == 10) throw NoSolution("no stabilizing solution at item 10");
    return items_text(b, e);
  };
  std::string before;
  o.on_result = [&](int, int, int, std::string&& text) {
    before += text;
    return true;
  };
  if (g_session->root()) {
    CHECK_THROWS_WITH_AS(run_farm(*g_session, o), "no stabilizing solution at item 10", NoSolution);
    CHECK(before == items_text(0, 10));  // the chunks before the failed one, as one process passes them on
  } else {
    CHECK_NOTHROW(run_farm(*g_session, o));
  }
  // Every rank is back: the next farm runs on all of them.
  FarmOptions next;
  next.begin = 0, next.end = 6, next.chunk = 1;
  next.run = items_text;
  std::string all;
  next.on_result = [&](int, int, int, std::string&& text) {
    all += text;
    return true;
  };
  const FarmReport r = run_farm(*g_session, next);
  if (g_session->root()) CHECK(all == items_text(0, 6));
  (void)r;
}

TEST_CASE("work farm: on_result returning false stops it at that chunk") {
  FarmOptions o;
  o.begin = 0, o.end = 40, o.chunk = 2;
  o.run = items_text;
  int seen = 0;
  o.on_result = [&](int, int, int, std::string&&) { return ++seen < 3; };
  const FarmReport r = run_farm(*g_session, o);
  if (g_session->root()) {
    CHECK(r.stopped);
    CHECK_FALSE(r.interrupted);
    CHECK(r.chunks_done == 3);
    CHECK(seen == 3);
  }
  // Asking to stop at the last chunk is no stop.
  o.begin = 0, o.end = 6, o.chunk = 2, seen = 0;
  const FarmReport last = run_farm(*g_session, o);
  if (g_session->root()) {
    CHECK(seen == 3);
    CHECK_FALSE(last.stopped);
    CHECK(last.chunks_done == 3);
  }
}

TEST_CASE("work farm: no items, and bad options") {
  FarmOptions o;
  o.begin = 5, o.end = 5, o.chunk = 1;
  o.run = items_text;
  int seen = 0;
  o.on_result = [&](int, int, int, std::string&&) { return ++seen > 0; };
  const FarmReport r = run_farm(*g_session, o);  // every rank told at once
  CHECK(seen == 0);
  if (g_session->root()) CHECK(r.chunks == 0);
  o.end = 4;
  CHECK_THROWS_AS(run_farm(*g_session, o), InvalidArgument);  // on every rank: nothing is handed out
  o.end = 6, o.chunk = 0;
  CHECK_THROWS_AS(run_farm(*g_session, o), InvalidArgument);
}

TEST_CASE("MpiSession::agree: one rank's error stops every rank, naming it") {
  CHECK(g_session->size() >= 2);
  const int last = g_session->size() - 1;
  const auto prepare = [&] {
    if (g_session->rank() == last) throw InvalidArgument("--gait: no such file on this node");
  };
  if (g_session->rank() == last)
    CHECK_THROWS_WITH_AS(g_session->agree(prepare), "--gait: no such file on this node", InvalidArgument);
  else
    CHECK_THROWS_WITH_AS(g_session->agree(prepare),
                         ("rank " + std::to_string(last) + ": --gait: no such file on this node").c_str(),
                         InvalidArgument);
  CHECK_NOTHROW(g_session->agree([] {}));
}

TEST_CASE("farm rounds: each round's input reaches every rank; a failed round leaves them serving; the end") {
  const auto text_of = [](const std::string& input, int b, int e) { return input + ":" + items_text(b, e); };
  if (!g_session->root()) {
    serve_farm_rounds(*g_session, [&](const std::string& input) {
      if (input == "refused") throw InvalidArgument("this rank refuses the input '" + input + "'");
      return std::function<std::string(int, int)>([input, text_of](int b, int e) { return text_of(input, b, e); });
    });
    CHECK_THROWS_AS(run_farm_round(*g_session, "x", FarmOptions{}), InvalidArgument);  // rank 0's call
    return;
  }
  CHECK_THROWS_AS(serve_farm_rounds(*g_session, {}), InvalidArgument);  // the other ranks' call
  const auto round = [&](const std::string& input, bool slow_here) {
    FarmOptions o;
    o.begin = 0, o.end = static_cast<int>(input.size()), o.chunk = 1;
    // Rank 0's own chunks slowed down: the other ranks surely get some.
    o.run = [&, input, slow_here](int b, int e) {
      if (slow_here) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      return text_of(input, b, e);
    };
    std::string all;
    o.on_result = [&](int, int b, int e, std::string&& text) {
      CHECK(text == text_of(input, b, e));  // the other ranks ran it from this round's input
      all += text;
      return true;
    };
    const FarmReport r = run_farm_round(*g_session, input, o);
    std::string expected;
    for (int i = 0; i < o.end; ++i) expected += text_of(input, i, i + 1);
    CHECK(all == expected);
    return r;
  };
  for (const std::string input : {"first", "the second round", "3"}) {
    CAPTURE(input);
    const FarmReport r = round(input, input.size() > 10);
    CHECK(r.chunks_done == static_cast<int>(input.size()));
    if (input.size() > 10)
      for (int n : r.chunks_by_rank) CHECK(n >= 1);
  }
  CHECK_THROWS_WITH_AS(round("refused", true), "this rank refuses the input 'refused'", InvalidArgument);
  round("after the failed one", true);  // every rank still serves
  end_farm_rounds(*g_session);
}

int main(int argc, char** argv) {
  g_session.emplace();
  doctest::Context context(argc, argv);
  // Only rank 0 reports; every rank's failures count in its exit status.
  if (!g_session->root()) context.setOption("out", "/dev/null");
  const int status = context.run();
  g_session.reset();
  return status;
}
