#pragma once
// The brute-force map of the extremities (Section 4.5, Algorithm 1 top) with multi-initialisation
// (Section 4.9): every permutation of the first M target samples against the first M source samples,
// scored by D_iso with on-the-fly reodesics through the permutation's own first three matches.
#include <vector>

#include "reodesic/match/correspondence.h"

namespace reodesic {

struct BruteForceOptions {
  int num_extremities = 5;  // M = 5 (Section 4.5; 7 for shapes with many extremities, Section 4.10)
  int keep = 12;            // c = 12 best maps kept for multi-initialisation (Section 4.9)
  DistanceKind distance = DistanceKind::Reodesic;
};

struct ScoredMap {
  SparseMap map;
  double distortion = 0;  // D_iso (Eq. 7)
};

// All M! permutations (M <= 9), the `keep` lowest-distortion ones in ascending D_iso (ties: earlier
// permutation in lexicographic order first).
std::vector<ScoredMap> brute_force_maps(const ShapeData& S, const ShapeData& T, const BruteForceOptions& options);

}  // namespace reodesic
