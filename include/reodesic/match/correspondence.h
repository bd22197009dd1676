#pragma once
// Sparse correspondences between the two shapes, as vertex pairs, and the isometric distortion D_iso
// measured with on-the-fly reodesics (Sections 4.1-4.3, 4.5).
#include <vector>

#include "reodesic/match/shape_data.h"

namespace reodesic {

// One match (s, t): source vertex s corresponds to target vertex t. `vote` is the fuzzy vote of the
// sparse stage (Section 4.6), 0 elsewhere.
struct VertexMatch {
  int source = -1;
  int target = -1;
  double vote = 0;
  friend bool operator==(const VertexMatch& a, const VertexMatch& b) {
    return a.source == b.source && a.target == b.target;
  }
};
using SparseMap = std::vector<VertexMatch>;

// How distances between two shapes are compared.
enum class DistanceKind {
  Reodesic,  // on-the-fly reodesics, Eqs. (3)-(4) (the paper's)
  Geodesic,  // plain geodesics g (the "pure geo." ablation of Table 2)
};

// The pair of distances (d(s_i, s_l), d(t_j, t_m)) compared between the shapes. With reodesics: the
// through-match (a_k, b_k) of `robust` that makes g(s_i,a_k)+g(a_k,s_l) closest to
// g(t_j,b_k)+g(b_k,t_m) (Eq. 3), and those two sums (Eq. 4). Every anchor of `robust` must have
// distance rows on its shape (samples always do; see ShapeData::ensure_rows).
struct DistancePair {
  double source = 0, target = 0;
};
DistancePair compared_distances(const ShapeData& S, const ShapeData& T, const SparseMap& robust,
                                int s_i, int s_l, int t_j, int t_m, DistanceKind kind);

// The isometric distortion of Eq. (7) with the per-match contributions d_iso of Eq. (8), distances in
// unit-area units. Pairs compared with `compared_distances` against `robust`. Every vertex of `map`
// must have distance rows too (plain geodesics need g(s_i, s_l)).
struct Distortion {
  double total = 0;                 // D_iso (Eq. 7)
  std::vector<double> per_match;    // d_iso(s_i, t_j) (Eq. 8), in the order of `map`
};
Distortion isometric_distortion(const ShapeData& S, const ShapeData& T, const SparseMap& map,
                                const SparseMap& robust, DistanceKind kind);

// Orientation agreement of a map (not in the paper): for each match (s, t), the two other matches
// nearest to s, (p, q), span a small geodesic triangle whose winding about the surface normal at s,
// sign(n_s . ((p - s) x (q - s))), a correct map keeps at t and a left-right reflection reverses. Small
// triangles are nearly rigid under articulation, so the share of matches whose winding agrees is
// close to 1 for a correct map and close to 0 for a symmetric flip, which D_iso cannot tell apart on
// an intrinsically symmetric shape (Section 6). Needs consistently oriented faces on both meshes.
double orientation_agreement(const ShapeData& S, const ShapeData& T, const SparseMap& map);

// The first `count` matches of `map` in farthest-point order of their source vertices (source sample
// rows ascending), the "10 farthest matches" of Sections 4.6.2 and 4.7.
SparseMap farthest_matches(const ShapeData& S, const SparseMap& map, int count);

}  // namespace reodesic
