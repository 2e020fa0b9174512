// The relabelling at touchdown: the coordinates of one support phase in terms of the other's.
//
// Every link's absolute angle φ (the direction of its upper end → lower end is (sin φ, −cos φ), zero
// in the home pose) does not depend on which foot is the stance foot, and each phase's coordinates are
// differences of absolute angles: the coordinate of the joint between links a (inward, toward the
// stance foot) and b is q_j = φ_b − φ_a, the stance ankle's is the stance link's φ. With φ = A q in
// either phase (A unimodular, integer), q_to = A_to⁻¹ A_from q_from =: R q_from, a constant integer
// matrix (no offset: both phases' coordinates vanish in the home pose). A joint between the two feet
// is measured outward from the other foot after touchdown, so its sign flips; the new stance ankle's
// coordinate is the absolute angle of the new stance link, a signed sum of the old coordinates.
// The same R maps velocities, q̇_to = R q̇_from.
#pragma once

#include <string>
#include <vector>

#include "generator/dynamics/support_phase.h"
#include "generator/model/link_table.h"

namespace bipedlqr::gen {

/// A support phase's tree without its model: its coordinates (the joints, in the order
/// derive_support_phase gives them) and the two table links each joins.
struct PhaseTree {
  std::vector<std::string> coordinates;
  std::vector<int> outer;  ///< per coordinate: the table link away from the stance foot
  std::vector<int> inner;  ///< per coordinate: the table link toward it (−1: the ground, for the stance ankle)
};

/// The tree of the phase standing on feet[stance_foot] (breadth-first from the stance link, as
/// derive_support_phase re-roots it).
PhaseTree phase_tree(const LinkTable& table, int stance_foot);

/// R (n×n, row-major, integer): the coordinates of the phase standing on `to` (rows, in its
/// coordinate order) in terms of `from`'s (columns), q_to = R q_from.
std::vector<int> relabelling(const SupportPhase& from, const PhaseTree& to);

}  // namespace bipedlqr::gen
