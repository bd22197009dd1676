#pragma once
// The dense map (Sections 4.7-4.8, Algorithm 1 bottom): every source vertex goes to the target vertex
// with the nearest heat vector (L_inf) towards the supplemented robust map, among the target vertices
// that pass the reodesic-ratio and HKS filters against the winner triplet; the consistency filter then
// rejects a candidate whose own best match lands farther than zeta from the vertex (Eqs. 12-13).
#include <span>
#include <vector>

#include "reodesic/match/correspondence.h"
#include "reodesic/match/sparse_map.h"

namespace reodesic {

// What a vertex is compared by in the dense stage.
enum class DenseDescriptor {
  Heat,             // heat vectors towards the anchors, unit length, L_inf (Section 4.7, the paper's)
  GeodesicVector,   // geodesic distances to the anchors, unit length, L_inf (Table 2 "Pure geo.")
  AnchorDistances,  // raw geodesic distances to the anchors, mean absolute difference (Eq. 10's idea)
};

struct DenseOptions {
  // The same skips as in the sparse stage (Section 4.8), but a looser ratio band: 0.5 instead of 0.95.
  // The winner triplet's targets are samples up to half a sampling radius off their true images
  // (SCAPE 002->003: 37 % of vertices had no candidate at 0.95, 0.1 % at 0.8), and the data's pairs
  // are less isometric than the band: the TOSCA dog's true distances differ by 9 % on average between
  // its poses, and at 0.8 its two near paws (22 % of its vertices, next to two triplet vertices) had
  // no candidate, though let through they are matched as well as the rest (D_grd 6.08 -> 6.11). The
  // paper leaves nothing unmatched on clean pairs (its Section 5.3.3). At 0.5 the band still refuses a
  // vertex whose distance to a triplet vertex halves or doubles: TOSCA 7.63 at 5.2 % unmatched ->
  // 7.60 at 1.8 %, SCAPE 6.11 / 2.6 % -> 6.09 / 0.6 %, SHREC'19 4.21 / 8.8 % -> 4.23 / 4.8 % (NOTES.md
  // section 47). Where the topology differs the matcher turns the filter off.
  // The HKS tolerance is looser too, 0.2 instead of 0.1: on pairs far from isometric the HKS of the
  // right vertex drifts (SCAPE 002->007: 16 % unmatched at 0.1, 6 % at 0.2, the same D_grd); on all
  // of SCAPE unmatched 7.1 % -> 3.9 %, mean D_grd 18.07 -> 18.34 (NOTES.md).
  FilterOptions filter{.rho = 0.5, .hks_tolerance = 0.2};
  // Default AnchorDistances: on SCAPE 000->001 D_grd 2.49 against 5.98 with heat vectors (NOTES.md).
  DenseDescriptor descriptor = DenseDescriptor::AnchorDistances;
  int neighbours = 48;              // AnchorDistances: candidates from the 48 nearest in anchor-distance space
  // Where the filters leave none of the nearest neighbours, 4x as many are asked for, up to this many
  // times (not in the paper). Fills in, at a cost in accuracy: SCAPE 0.1 % unmatched at 2 rounds but
  // 19.3 mean D_grd (18.9), TOSCA 2.3 % but 12.1 (9.6): the vertices the filters left were mostly in
  // wrongly mapped parts (the cat's and dog's hind legs; NOTES.md section 26).
  int widen_rounds = 0;
  // AnchorDistances: weights (sigma / (d + sigma))^p towards the query's near anchors (as in polish.h);
  // SCAPE 000->001 with polished samples: D_grd 1.94 / 1.80 / 1.76 at p = 1 / 2 / 3 (NOTES.md).
  double anchor_weight_power = 2.0;
  double trim_keep = 1.0;           // AnchorDistances: mean over the closest share of the anchors (1 = all)
  // Local refinement of the full dense map (not in the paper): each matched vertex's image moves, within
  // the geodesic ball of refine_radius target sampling radii around it, to the vertex whose distances
  // to the images of the vertex's refine_anchors nearest anchors agree best (weighted L1, weights as
  // above). The dense choice compares all anchors, and on a pose that is not isometric the far ones
  // pull an image off; the nearest ones bend least. Prototype on fixed maps (NOTES.md section 22):
  // FAUST 000->001 2.53 -> 1.95, SCAPE 000->001 1.83 -> 1.62, 007->008 9.63 -> 9.53; in the matcher
  // FAUST mean / median 8.61 / 2.64 -> 8.13 / 2.14, SCAPE 19.29 / 8.27 -> 18.94 / 8.16. 0 = off.
  int refine_anchors = 16;
  double refine_radius = 1.0;     // 0.5: FAUST 8.18 / 2.27, 1.0: 8.13 / 2.14 (mean / median), 2.0: as 1.0
  double refine_max_edges = 12;   // and at most this many mean edge lengths (the cost at high resolution)
  // The HKS prior of polish.h in the local refinement (not in the paper): a candidate image u of v
  // costs, besides its distance terms, refine_hks_weight x (the sum of v's anchor weights) x the
  // target's sampling radius x |f_S(v) - f_T(u)| / 0.1, f being Section 4.8's HKS. 0 = off. The
  // matcher sets it only where stage 5f runs (MatchOptions::dense_hks_prior).
  double refine_hks_weight = 0.0;
  // Shortcuts (not in the paper; AnchorDistances only): +1 when the source has more handles, -1 when
  // the target has, 0 off. Anchor pairs whose distance on the noisy shape is shorter than on the other
  // by more than shortcut_relative of it plus shortcut_radii sampling radii are taken as shortened by
  // the noise. A vertex then ignores the anchors shortened from its two nearest anchors, and takes its
  // candidates from the vertices near the images of its nearest anchors (their sorted distances)
  // instead of the nearest neighbours in anchor-distance space.
  int shortcut_sign = 0;
  double shortcut_relative = 0.25;
  double shortcut_radii = 1.0;
  bool consistency_filter = true;   // Section 4.8, Fig. 9
  // true: the back match v' of a target vertex that no source vertex reaches through the filters is
  // its nearest source vertex in anchor-distance space, unfiltered (the paper's v' is "the best match
  // for z", Section 4.8). false (default): such targets have no v' and fail the test. On the TOSCA
  // dog (AGD extremities) 1585 of 1617 inconsistent vertices were of this kind, matched as well as
  // the rest once let through; but over the sets the vertices it lets through are worse than the
  // average, and every set's mean D_grd rises 1-3 % for about 1 point less unmatched (SCAPE 18.9 ->
  // 19.1, 3.0 -> 1.9 %; TOSCA 9.6 -> 9.9, 9.4 -> 8.3 %; NOTES.md section 26).
  bool unfiltered_back_match = false;
  double zeta_fraction = 0.1;       // zeta = 0.1 x the largest geodesic distance on the shape
  bool complete = false;            // match every vertex (for benchmarks that need full maps)
};

struct DenseResult {
  std::vector<int> map;  // per source vertex: target vertex or -1 (unmatched)
  int unmatched = 0;
  int no_candidate = 0;    // vertices for which no target passed the filters
  int inconsistent = 0;    // vertices all of whose candidates failed the consistency test
  double mean_candidates = 0;
  int shortcut_pairs = 0;    // anchor pairs taken as shortened by the noise (DenseOptions::shortcut_sign)
  int shortcut_vertices = 0; // source vertices that ignore at least one anchor for it
};

// `anchors`: phi'_robust with repeats (Section 4.7); `triplet`: the winner triplet phi*_brute3. Every
// anchor and triplet vertex must have distance rows on its shape. With `only`, just those source
// vertices are matched (the others stay -1 and count as unmatched); each gets the same target as in
// the full map, at the cost of its own candidates' backward matches only (and without the local
// refinement, which only the full map gets). `refinement_anchors`: if given, the local refinement
// re-places each image against its nearest of these (the fine anchors of the matcher's stage 5g, each
// with distance rows on its shape) instead of `anchors`, without shortcut masks.
DenseResult dense_map(const ShapeData& S, const ShapeData& T, const SparseMap& anchors,
                      const SparseMap& triplet, const DenseOptions& options, std::span<const int> only = {},
                      const SparseMap& refinement_anchors = {});

}  // namespace reodesic
