#pragma once
// Trim, recover, refine (Section 4.6.2): drop low-vote matches, bring back those whose target agrees
// with the distances to the robust triplet, then move every matched target within a small geodesic
// patch to the vertex best fitting Eq. (10), growing the robust map with the confident matches.
#include "reodesic/match/correspondence.h"
#include "reodesic/match/sparse_map.h"

namespace reodesic {

struct RefineOptions {
  bool enabled = true;            // Table 2 "Ref. off" / "Ref. on"
  int rounds = 3;                 // "a few rounds" (METHOD-NOTES)
  double zeta_fraction = 0.1;     // zeta = 0.1 x the largest geodesic distance on the target
  double patch_radius = 1.5;      // refinement patch: geodesic ball of this many target sampling radii
  double confident_edges = 3.0;   // a match moving less than 3 mean edge lengths is confident
  int farthest_matches = 10;      // robust map of later rounds: the triplet + 10 farthest matches
  bool refine_triplet = true;     // later rounds use the triplet's refined targets (not in the paper)
};

struct RefineResult {
  SparseMap map;     // the trimmed, recovered and refined sparse map (targets may now be any vertex)
  SparseMap robust;  // the final phi_robust: winner triplet + farthest matches + confident matches
  int trimmed = 0, recovered = 0, confident = 0;
};

// Eq. (10): the vertex w among `candidates` minimising ||g(s, {a_k}) - g(w, {b_k})||_2 over `robust`.
int best_by_anchor_distances(const ShapeData& S, const ShapeData& T, const SparseMap& robust, int s,
                             const std::vector<int>& candidates);

// One refinement move: the target of `m` goes to the Eq. (10) optimum within the geodesic ball of
// `radius` around it.
VertexMatch refine_match(const ShapeData& S, const ShapeData& T, const SparseMap& robust, const VertexMatch& m,
                         double radius);

// Needs distance rows on T for the targets it visits, so T is not const (ShapeData::ensure_rows).
RefineResult trim_recover_refine(const ShapeData& S, ShapeData& T, const SparseResult& sparse,
                                 const RefineOptions& options);

}  // namespace reodesic
