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

// --- Names. ---

/// Bytes of a model, link, joint or foot name. The longest file name bipedgen derives from names
/// of this length, <foot>_ssp_locked_<joint>.cpp, has 64 + 12 + 64 + 4 = 144 bytes, within the
/// 255 that common file systems allow.
inline constexpr std::size_t kMaxNameBytes = 64;

// --- Numbers. ---

/// The magnitudes a non-zero number of a link table may have: every input is a normal double in
/// [1e-100, 1e100], so that the products the kernels' constants are made of (mass × length²,
/// mass × gravity × length, sums of these over the links) stay finite and normal; those are checked
/// as well, against kMinConstant and kMaxConstant.
inline constexpr double kMinMagnitude = 1e-100;
inline constexpr double kMaxMagnitude = 1e100;
/// The magnitudes a constant derived for the kernels may have: 2^±1000, a margin of 2^22 from the
/// smallest normal double and of 2^24 from the largest, for the rational factors (1/2, 2, sums of a
/// few like terms) the derivation applies to the bounded products.
inline constexpr double kMinConstant = 0x1p-1000;
inline constexpr double kMaxConstant = 0x1p1000;

// --- The symbolic stage. ---

/// Links of a model that bipedgen derives. The derivation's cost grows steeply with the number of
/// links (a 12-link chain takes seconds, and each further link multiplies the work), so a larger
/// table is refused before any derivation work, with this limit and the table's size in the message.
inline constexpr int kMaxLinks = 64;

}  // namespace bipedlqr::gen
