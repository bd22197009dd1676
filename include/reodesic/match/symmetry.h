#pragma once
// Symmetric-flip alleviation (Section 4.9): extremities with nearly equal average geodesic distance
// (AGD, symmetry-invariant) are clustered into symmetric pairs (left/right hand, left/right foot), and
// flipped versions of a brute-force map swap the matches within the clusters.
#include <array>
#include <vector>

#include "reodesic/match/correspondence.h"

namespace reodesic {

struct SymmetryOptions {
  bool enabled = true;
  // Two extremities form a symmetric pair when each is the other's closest in AGD and their AGDs differ
  // by at most this fraction of the larger ("close enough", Section 4.9; the paper gives no number).
  double agd_tolerance = 0.05;
};

// Symmetric pairs among the first M samples of `shape` (as vertex ids), in sample order.
std::vector<std::array<int, 2>> symmetric_pairs(const ShapeData& shape, int M, const SymmetryOptions& options);

// The bilateral flip (every pair swapped) and, when there is more than one pair, each one-way flip
// (one pair swapped), of `map`'s targets. Flips that leave the map unchanged are omitted.
std::vector<SparseMap> flipped_maps(const SparseMap& map, const std::vector<std::array<int, 2>>& target_pairs);

}  // namespace reodesic
