// libFuzzer harness over the reader of `bipedlqr care --input`: the bytes are the JSON text, turned
// into A, B, Q, R (and N) by parse_care_input, as the command does before it calls the solver (left
// out: its cost grows with the sizes the input chooses). An InvalidArgument is the documented
// answer to a bad input (exit 2); any other exception, a crash, a sanitizer report or a hang is a
// finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "cli/care_input.h"
#include "runtime/common/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {  // NOLINT(readability-identifier-naming)
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    bipedlqr::cli::parse_care_input(text, "--input fuzz.json");
  } catch (const bipedlqr::InvalidArgument&) {}
  return 0;
}
