// The limits bipedgen puts on its input, in one place. Each is far above any real link table (the
// shipped ones have 5 links, lines under 110 bytes, keys of one part and one level of nesting), so
// that it never refuses a table someone meant to write, and each bounds what reaches a stage that
// would otherwise crash or run without end on hostile input. README.md ("Link tables") lists them.
#pragma once

#include <cstddef>

namespace bipedlqr::gen {

// --- What reaches the TOML parser (checked by a pre-scan of the text before parsing). ---

/// Bytes of a link table file. A link is ~150 bytes of TOML, so this admits ~50 000 links with
/// comments; validation is linear, so such a table is read and refused in well under a second.
inline constexpr std::size_t kMaxTableBytes = std::size_t{8} << 20;
/// Bytes of one line. Real lines are a key and a number or a name; even a long description stays
/// far below this.
inline constexpr std::size_t kMaxLineBytes = std::size_t{64} << 10;
/// Parts of one key or table header (a.b.c has 3). toml++ descends once per part, recursively, so
/// a key of 60 000 parts overflows the stack; a link table's keys have one part.
inline constexpr int kMaxKeyParts = 64;
/// Depth of nested arrays and inline tables. A link table nests one array (coordinates); toml++
/// also recurses here (it stops at 256 itself).
inline constexpr int kMaxNesting = 64;

}  // namespace bipedlqr::gen
