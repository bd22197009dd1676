#pragma once
// The sparse map (Section 4.6, Algorithm 1 middle): for a triplet of robust matches, every source sample
// pair looks for the most similar target sample pair by comparing heat vectors (Eq. 9) along their
// augmented shortest paths, casts fuzzy votes 1 - delta at the endpoints, and the votes become a
// one-to-one map (Section 4.6.1). The filters of Section 4.8 skip incompatible pairs first.
#include <vector>

#include "reodesic/match/correspondence.h"

namespace reodesic {

struct FilterOptions {
  bool reodesic_filter = true;  // Eq. (11) on/off (Table 2 "Filt. off")
  double rho = 0.95;            // skip when rho < 0.95 (Section 4.8)
  // Absolute slack added to both distances of the ratio, in mean target edge lengths. The paper's pure
  // ratio rejects everything within a few edges of a triplet vertex (0.95 of a tiny distance is a ring
  // thinner than one edge); this slack only matters there. Not in the paper.
  double ratio_slack_edges = 2.0;
  bool hks_filter = true;       // skip when |f(s) - f(t)| > hks_tolerance (Section 4.8)
  double hks_tolerance = 0.1;
};

// Eq. (11) for one distance pair, with the absolute slack: (min + slack) >= rho (max + slack).
inline bool ratio_compatible(double ds, double dt, double rho, double slack) {
  const double lo = ds < dt ? ds : dt, hi = ds < dt ? dt : ds;
  return lo + slack >= rho * (hi + slack);  // false for infinite (unreachable) distances
}

struct SparseOptions {
  int path_vertices = 10;      // U = 10 (Section 4.6)
  bool heat_vectors = true;    // false: geodesic vectors r_pu (Fig. 5, Table 2 "Pure geo.")
  DistanceKind distance = DistanceKind::Reodesic;
  FilterOptions filter;
};

// U path vertices spaced evenly by arc length along the shortest path between every ordered pair of
// samples, both endpoints included (Section 4.6, P_il), and the heat kernel from each of them to every
// sample (Eq. 9's k_tau(p_u, r)) at the shape's heat times, if they are set. Only the path vertices
// carry heat values: a few thousand vertices by N by the heat times, not #V by N.
class SamplePaths {
 public:
  SamplePaths(const ShapeData& shape, int path_vertices);
  // U vertices from sample row i to sample row l; nullptr if l is unreachable from i.
  const int* path(int i, int l) const;
  int path_vertices() const { return U_; }
  bool has_heat() const { return !heat_.empty(); }  // false if the shape's heat times were not set
  // k_tau(v, sample) at heat time index ti, for a vertex v on some path.
  double heat(int ti, int v, int sample_row) const {
    const auto slot = static_cast<std::size_t>(slot_[static_cast<std::size_t>(v)]);
    return heat_[(slot * static_cast<std::size_t>(N_) + static_cast<std::size_t>(sample_row)) * times_ + static_cast<std::size_t>(ti)];
  }

 private:
  int N_ = 0, U_ = 0;
  std::vector<int> vertices_;  // N * N * U, -1 where none
  std::vector<int> slot_;      // per vertex: its row in heat_, -1 if on no path
  // Path vertex by sample by heat time, the times innermost: Eq. 9 reads all times of one vertex and
  // sample together.
  std::vector<double> heat_;
  std::size_t times_ = 0;
};

struct SparseResult {
  SparseMap map;        // sample pairs with their votes; one-to-one
  double distortion = 0;  // D_iso (Eq. 7) with reodesics through `triplet`
  SparseMap triplet;    // phi_brute3 that produced it
  double geodesic_distortion = 0;  // D_iso with plain geodesics (diagnostic)
  double refined_distortion = -1;  // D_iso after trim/recover/refine, if it was refined (matcher)
};

// Eq. (11) and the HKS filter for a sample match (s_i, t_j) against a triplet (used also in 4.7).
bool endpoint_compatible(const ShapeData& S, const ShapeData& T, const SparseMap& triplet, int s, int t,
                         const SparseOptions& options);

// One run of Section 4.6 for one triplet of robust matches (vertices that are samples on both shapes).
SparseResult sparse_map_from_triplet(const ShapeData& S, const ShapeData& T, const SamplePaths& PS,
                                     const SamplePaths& PT, const SparseMap& triplet, const SparseOptions& options);

}  // namespace reodesic
