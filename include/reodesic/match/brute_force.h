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
  // Spare extremities (not in the paper): the M extremities of each shape are also matched into the
  // first M + spare samples of the other. A shortcut tunnel or glued limb can make an extremity less
  // extreme (a hand tied to the hip), so that it drops out of the first M farthest-point samples on
  // the noisy shape only and no permutation of the M has three right matches (the demo's tunnel pair:
  // 2 of 5). 0 = the paper's M! permutations; the matcher sets it (MatchOptions::spare_extremities).
  int spare_extremities = 0;
  bool widen_source = true, widen_target = true;  // which shape's samples the spares come from
  DistanceKind distance = DistanceKind::Reodesic;
};

struct ScoredMap {
  SparseMap map;
  double distortion = 0;  // D_iso (Eq. 7)
};

// All M! permutations (M <= 9) and, with spare extremities, every injection of the M source
// extremities into the first M + spare target samples and of M of the first M + spare source samples
// onto the M target extremities; the `keep` lowest-distortion maps in ascending D_iso (ties: the earlier
// generated first). Each map lists its matches in source sample order.
std::vector<ScoredMap> brute_force_maps(const ShapeData& S, const ShapeData& T, const BruteForceOptions& options);

}  // namespace reodesic
