// Farms in rounds, for work whose items are known only once the round before has been judged (the
// generations of a population algorithm): rank 0 decides each round and sends its input (bytes: the
// points to evaluate) to every rank; the round is then a run_farm, whose chunks any rank runs from
// that input. Only the thread that made the MpiSession calls MPI.
#pragma once

#include <functional>
#include <string>

#include "runtime/distributed/mpi_session.h"
#include "runtime/distributed/work_farm.h"

namespace bipedlqr::distributed {

/// Rank 0: one round. `input` reaches every other rank (its serve_farm_rounds), then the round is
/// run_farm(session, options) there as here (begin, end and chunk are sent along; the other ranks
/// run chunks with the run their make_run gives for the input). Returns and throws what run_farm
/// does. Throws InvalidArgument on another rank than 0.
FarmReport run_farm_round(const MpiSession& session, const std::string& input, const FarmOptions& options);

/// Rank 0: there are no more rounds: serve_farm_rounds returns on every other rank. Once, after the
/// last round, also after a round that threw (the other ranks are back waiting for the next) — but
/// not after an interrupted one (FarmReport::interrupted: they are still in that farm; the job is
/// being torn down). Throws InvalidArgument on another rank than 0.
void end_farm_rounds(const MpiSession& session);

/// The other ranks: serves rounds until rank 0 ends them. For each, make_run(input) gives the run
/// of the round's chunks (FarmOptions::run); it may throw, which fails that round as a chunk's error
/// would (rank 0 throws it). Waits by testing and sleeping (no core spun). Throws InvalidArgument on
/// rank 0.
void serve_farm_rounds(
    const MpiSession& session,
    const std::function<std::function<std::string(int b, int e)>(const std::string& input)>& make_run);

}  // namespace bipedlqr::distributed
