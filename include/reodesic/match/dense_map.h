#pragma once
// The dense map (Sections 4.7-4.8, Algorithm 1 bottom): every source vertex goes to the target vertex
// with the nearest heat vector (L_inf) towards the supplemented robust map, among the target vertices
// that pass the reodesic-ratio and HKS filters against the winner triplet; the consistency filter then
// rejects a candidate whose own best match lands farther than zeta from the vertex (Eqs. 12-13).
#include <vector>

#include "reodesic/match/correspondence.h"
#include "reodesic/match/sparse_map.h"

namespace reodesic {

struct DenseOptions {
  FilterOptions filter;             // the same skips as in the sparse stage (Section 4.8)
  bool heat_vectors = true;         // false: geodesic vectors (Table 2 "Pure geo.")
  bool consistency_filter = true;   // Section 4.8, Fig. 9
  double zeta_fraction = 0.1;       // zeta = 0.1 x the largest geodesic distance on the shape
  bool complete = false;            // match every vertex (for benchmarks that need full maps)
};

struct DenseResult {
  std::vector<int> map;  // per source vertex: target vertex or -1 (unmatched)
  int unmatched = 0;
  int no_candidate = 0;    // vertices for which no target passed the filters
  int inconsistent = 0;    // vertices all of whose candidates failed the consistency test
  double mean_candidates = 0;
};

// `anchors`: phi'_robust with repeats (Section 4.7); `triplet`: the winner triplet phi*_brute3. Every
// anchor and triplet vertex must have distance rows on its shape.
DenseResult dense_map(const ShapeData& S, const ShapeData& T, const SparseMap& anchors,
                      const SparseMap& triplet, const DenseOptions& options);

}  // namespace reodesic
