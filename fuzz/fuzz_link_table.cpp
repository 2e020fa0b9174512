// libFuzzer harness over the link-table reader: the bytes are a link table's text, read and
// validated as bipedgen does before any derivation (parse_link_table, then check_model_size). The
// symbolic derivation is left out: it is slow by nature (its size limit is what check_model_size
// enforces), and a harness must run thousands of inputs a second. A LinkTableError is the
// documented answer to a bad table; any other exception, a crash, a sanitizer report or a hang is
// a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "generator/model/link_table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {  // NOLINT(readability-identifier-naming)
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const bipedlqr::gen::LinkTable table = bipedlqr::gen::parse_link_table(text, "fuzz.toml");
    bipedlqr::gen::check_model_size(table);
  } catch (const bipedlqr::gen::LinkTableError&) {}
  return 0;
}
