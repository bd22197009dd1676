#pragma once
// The whole method (Algorithm 1, Sections 4.1-4.9): samples and spectra on both shapes, the brute-force
// map of the extremities with multi-initialisation and symmetric flips, the sparse map by fuzzy votes
// over augmented paths, trim/recover/refine, and the dense map with consistency filtering.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reodesic/core/mesh.h"
#include "reodesic/geometry/handles.h"
#include "reodesic/match/brute_force.h"
#include "reodesic/match/dense_map.h"
#include "reodesic/match/nonrigid_icp.h"
#include "reodesic/match/polish.h"
#include "reodesic/match/refine.h"
#include "reodesic/match/rigidity.h"
#include "reodesic/match/shape_data.h"
#include "reodesic/match/sparse_map.h"
#include "reodesic/match/symmetry.h"

namespace reodesic {

struct HeatTimeOptions {
  int count = 5;            // five small times (Section 4.6)
  double fraction = 0.5;    // log-spaced over the lower `fraction` of [4ln10/lambda_E, 4ln10/lambda_1]
  std::vector<double> times;  // explicit times (unit-area units) override the two above
};

// When the brute force also tries the spare extremities (BruteForceOptions::spare_extremities).
enum class SpareExtremities {
  Never,                  // the paper: M! permutations of the first M samples
  WhenTopologyDiffers,    // only when the two meshes' Euler characteristics differ (a tunnel or glue)
  Always,
};

// Which rule picks the extremities (ShapeOptions::extremity_rule) for a pair.
enum class ExtremityChoice {
  Farthest,                // the paper: the first M farthest-point samples
  AgdMaxima,               // the local maxima of AGD on both shapes
  AgdWhenTopologyDiffers,  // AGD maxima when the Euler characteristics differ (a tunnel or glue), else farthest
  Snapped,                 // the first M farthest-point samples, each moved to the nearest AGD maximum
  // Snapped where both shapes have at least snap_vertices_per_sample vertices per sample, else as
  // AgdWhenTopologyDiffers (the default).
  Auto,
};

struct MatchOptions {
  ShapeOptions shape;             // N = 50 samples, E = 15 eigenpairs
  HeatTimeOptions heat;
  BruteForceOptions brute;        // M = 5, c = 12
  SymmetryOptions symmetry;       // flip alleviation (Section 4.9)
  SparseOptions sparse;           // U = 10, filters (Section 4.8)
  RefineOptions refine;           // Section 4.6.2
  PolishOptions polish;           // not in the paper: the samples polished against each other (polish.h)
  DenseOptions dense;             // Sections 4.7-4.8
  bool reodesics = true;          // false: plain geodesics everywhere (Table 2 "Pure geo.")
  // Off by default (the paper's brute force): they make SCAPE with 3 tunnels better (mean D_grd 51.9 ->
  // 43.6) but TOPKIDS worse (28.6 -> 45.8) and clean SCAPE much worse when always on (18.3 -> 35.3):
  // more initialisations, more wrong ones that win on D_iso (NOTES.md section 16).
  SpareExtremities spare_extremities = SpareExtremities::Never;
  // The true image of a source extremity lies within a sampling radius of a target extremity far more
  // often with AGD maxima: SCAPE 52 -> 60 of 60, FAUST 45 -> 50 of 50, TOSCA 21 -> 28 of 30, TOPKIDS
  // 51 -> 61 of 75, SCAPE with 3 tunnels 42 -> 51 of 60. But exact extremities make the symmetric flips
  // exact too, and the clean sets lose more pairs to flips than they gain (SCAPE mean D_grd 18.9 ->
  // 26.7, TOSCA 9.6 -> 47.6; FAUST 8.1 -> 6.8), while SCAPE with 3 tunnels gains (29.8 -> 24.9):
  // there the farthest-point rule puts two of five extremities on the torso (NOTES.md section 23).
  ExtremityChoice extremities = ExtremityChoice::Auto;
  // Auto: where a sample stands for this many vertices or more (a sampling radius of about 30 mean
  // edge lengths, sqrt(#V / N)), a limb's tip carries detail finer than the sampling (a hand's
  // fingers), and which fingertip the farthest-point rule takes depends on the order of the draw; so
  // the extremities snap to AGD maxima. KIDS (60K, isometric): 129.9 -> 4.7 mean D_grd; TOPKIDS
  // high resolution 84.6 (AGD maxima) -> 28.5; TOSCA michael 16.7 -> 16.3. Below it snapping is a
  // lottery of flips (FAUST 8.1 -> 11.7, TOSCA 9.6 -> 14.3; NOTES.md section 27).
  int snap_vertices_per_sample = 900;
  // The ratio filter of Eq. (11) in both stages when the Euler characteristics or the numbers of
  // boundary loops differ (false: off there, on for every other pair). A hole more or less detours
  // geodesics as a tunnel shortens them: TOPKIDS kid10 (two boundary loops, kid00 three, the same
  // Euler characteristic) 58.7 -> 5.6, TOPKIDS 30.1 -> 26.6 (NOTES.md section 29). Off under
  // noise, measured at c16bdd7 (NOTES.md section 25): SCAPE with 3 tunnels 24.9 -> 21.9 (unmatched 29.8 -> 10.0 %), TOPKIDS 30.5 -> 30.1 (18.5 ->
  // 13.6 %), shortcut 2.5 -> 2.6 (17.4 -> 4.2 %), the demo's tunnel figure 6.9 -> 3.6 (47 -> 0.4 %).
  // The dense stage's filter bounds plain geodesic distances to the triplet, which a tunnel shortens
  // on one shape only; switching off the dense one alone gives 30.3 on SCAPE with tunnels.
  bool ratio_filter_under_noise = false;
  // Pinholes (not in the paper): holes whose boundary is at most this many mean edge lengths long (a
  // missing triangle is 3, a missing vertex star about 6) count as closed when the two shapes'
  // topologies are compared, for every choice above and below that follows a difference. A geodesic
  // detours round such a hole by at most half its perimeter, about the dense map's precision; yet one
  // missing triangle made SCAPE 000->001 a pair "under noise" (no ratio filter, AGD extremities),
  // D_grd 0.19 -> 1.19 (NOTES.md section 66). Twice the genus (the handle count) is the same either way.
  // A stray triangle on a non-manifold edge leaves a boundary walk that does not close (a spur); spurs
  // as short are no boundary loop either (SCAPE 000->001 with one: 0.19 -> 0.98). 0: every hole counts.
  double pinhole_edges = 6.0;
  int spare_count = 2;            // how many spare extremities when they are used
  bool spare_noisy_side_only = false;  // WhenTopologyDiffers: spares from the lower-Euler-characteristic shape only
  // A sparse map needs this many matches to compete in the selection by D_iso: a handful of matches
  // can have a tiny mean distortion by chance. Not in the paper.
  int min_sparse_matches = 25;
  // The best sparse maps by D_iso that are refined before the final choice, by refined D_iso (1 = the
  // paper: refine the D_iso winner only). Not in the paper; see the matcher's stage 4. 12 since
  // session 16 (6 before): with the extremity rigidity and its classes (selection.h) the selection
  // no longer lets more wrong candidates win as it did in session 7 (10 finalists then: SCAPE 18.9 ->
  // 22.9), and the right initialisation's best maps are often 7th-12th by D_iso. SHREC'19 shape44 ->
  // shape24 and shape17 -> shape23 (the right extremity map is the 3rd brute-force map; 50.0 and 40.0
  // -> 5.0 and 4.0). With the both-ways ranking below (NOTES.md section 42), mean D_grd against 6:
  // SHREC'19 8.72 -> 4.21, SCAPE 7.08 -> 6.11, tosca-remeshed 3.53 -> 2.86, FAUST 2.39 -> 2.31, SCAPE
  // with 3 tunnels 15.84 -> 12.61; TOPKIDS 12.62 -> 12.96 and TOSCA 7.46 -> 7.63 lose a little.
  int select_refined = 12;
  // Finalists from different initialisations (the best sparse map of each), not the best maps overall.
  bool diverse_finalists = false;
  // Sparse maps whose orientation agreement (correspondence.h) is below this are finalists only when
  // too few others are left (0: no screen; not in the paper). A mirror image's sparse map reverses
  // most sample triangles; a right one keeps them less cleanly than its dense map does (0.26-0.65 on
  // humans, whose hands and feet confuse the winding; 0.65-0.90 on the TOSCA horse). The horse with
  // M = 7: its 50 best sparse maps by D_iso are mirror images (orientation 0.09-0.22) and all six
  // finalists were, against 0.80-0.90 for the right ones (NOTES.md section 29).
  double finalist_min_orientation = 0.3;
  // How the sparse maps are ranked for the finalists' places (Section 4.6.1: by D_iso). The paper's
  // D_iso takes on-the-fly reodesics through each map's own triplet, which lets a wrong triplet pick,
  // for each pair, whichever through-vertex fits best; on clean pairs plain geodesics rank better
  // (session 1). Where the Euler characteristics differ (a glued limb), the plain geodesics run
  // through the glue, and a right map can rank far down (TOPKIDS kid01 -> kid00: its one right-triplet
  // map is 2nd by reodesics and 40th by plain geodesics, so no finalist was right and the map swapped
  // the head with a hand, D_grd 57.3). So there (BothWhenTopologyDiffers, the default) the reodesic
  // ranking gets `reodesic_ranking_places` finalists' places of its own per brute-force scoring,
  // beside the `select_refined` of the plain-geodesic one, and the polished selection chooses among
  // all of them. Not in the paper; mean D_grd against Geodesic (NOTES.md section 34): TOPKIDS 22.05
  // -> 17.80 (kid01 57.3 -> 6.1, kid13 42.8 -> 36.0, kid14 26.8 -> 21.1; with 1 / 3 / 6 places 21.11 /
  // 17.89 / 18.36), SCAPE with 3 tunnels 28.02 and shortcut 2.64 -> 2.59. In session 12 both
  // everywhere (6 places) cost the clean sets (FAUST 6.97 -> 12.04, TOSCA 7.46 -> 14.09, SHREC'19
  // 8.91 -> 11.37), so they kept Geodesic. With the rigidity classes that no longer holds, and since
  // session 16 every pair gets both (Both, 6 places, beside 12 of the plain-geodesic ranking): on
  // SCAPE 004->005 the right initialisation's best map is 5th by reodesic D_iso and 34th by plain
  // geodesics (22.6 -> 7.3). Against 12 places of Geodesic alone: SCAPE 6.42 -> 6.11, TOSCA 9.52 ->
  // 7.63 (the dog 17.4 -> 6.1), SHREC'19 4.15 -> 4.21, TOPKIDS 13.64 -> 12.96. The paper's ranking
  // alone (Reodesic) is worse on every human set: FAUST 4.46, SHREC'19 8.79, TOSCA 14.09 (NOTES.md
  // section 42).
  enum class SparseRanking { Reodesic, Geodesic, Both, BothWhenTopologyDiffers };
  SparseRanking sparse_ranking = SparseRanking::Both;
  int reodesic_ranking_places = 6;
  // How the brute-force permutations are scored (Section 4.5). The paper's D_iso takes on-the-fly
  // reodesics through each permutation's own first three matches. Where a glued limb moves an
  // extremity (TOPKIDS kid02: a hand on the hip, so that an elbow and the chin become extremities and
  // only feet and head correspond), that choice of through-vertex lets the wrong permutations fit
  // best, and none of the c kept maps holds the three right matches; with plain geodesics two do.
  // Under tunnels the reodesics are worth more (SCAPE with 3 tunnels: 21.8 against 31.3 by geodesics
  // alone). Neither scoring is better on every pair, so by default (Both) the c best of each are
  // initialisations, each scoring with its own `select_refined` finalists, and the selection by
  // polished distortion chooses among all of them. Not in the paper; measured against Reodesic
  // (mean D_grd): SHREC'19 13.65 -> 8.91, TOPKIDS 26.6 -> 22.1, FAUST 8.16 -> 6.97, SCAPE with 3
  // tunnels 21.8 -> 28.0, 35.4 -> 31.2 and 37.6 -> 37.2 (seeds 1-3); SCAPE, TOSCA and the remeshed
  // sets keep their figures (NOTES.md section 33).
  enum class BruteScore { Reodesic, Geodesic, Both, BothWhenTopologyDiffers };
  BruteScore brute_score = BruteScore::Both;
  // Order the refined finalists by refined D_iso before the flip check (else keep the sparse ranking).
  bool order_finalists_by_refined_distortion = true;
  // Refine the winner triplet's targets before the dense filters use it (see the matcher's stage 5).
  bool refine_dense_triplet = true;
  // Symmetric-flip check by orientation (see the matcher's stage 5): how many refined finalists may be
  // taken to the dense map, and the share of sample triangles whose winding must agree to accept one.
  bool orientation_check = true;
  int orientation_tries = 12;  // per brute-force scoring and sparse ranking; 6 before session 16, with 6 finalists' places
  // 0.5, chance level, since session 8 (0.7 before): with the polished selection the threshold only
  // keeps mirror images (dense agreement 0.1-0.3) out, and right maps of coarse or far-from-isometric
  // pairs keep 0.55-0.65 (SHREC'19 shape1 -> shape44: 0.62, the truth 0.96). Mean D_grd at 0.7 / 0.6 /
  // 0.55 / 0.5: SHREC'19 20.2 / 17.1 / 13.7 / 13.7, SCAPE 18.9 / 18.9 / 18.5 / 18.3, TOSCA 9.5 / 7.7 /
  // 7.7 / 7.7, FAUST 8.16 at all four. Under topological noise the lower threshold loses: TOPKIDS 26.6
  // / 27.1 / 27.4 / 27.4, SCAPE with 3 tunnels 21.9 -> 24.3 at 0.5 (NOTES.md section 29), so pairs
  // that are not homeomorphic (see ratio_filter_under_noise) kept 0.7 until the extremity rigidity
  // (rigidity_weight) came to reject the turned and flipped maps that pass at 0.5: with it at weight
  // 10, SCAPE with 3 tunnels 25.75 at 0.7 -> 20.43 at 0.5 (at weight 20 and 0.5: 12.08, no pair
  // flipped, 5 before), TOPKIDS 12.55 either way (NOTES.md section 40).
  double orientation_threshold = 0.5;
  double orientation_threshold_under_noise = 0.5;
  // With polishing: every finalist tried is polished, and so is its reflected twin, and the lowest
  // polished distortion among those that keep the orientation wins (matcher stage 5; not in the
  // paper). Off: the first finalist whose dense map keeps the orientation wins, as in NOTES.md 5.
  bool select_polished = true;
  // With polishing: each candidate that keeps the orientation is ranked by its polished distortion
  // plus this weight times its extremities' rigidity (rigidity.h), both in target mean edges (0: by the
  // polished distortion alone; not in the paper). The body turned 180 degrees keeps the orientation
  // and often polishes lower than the right map (by 0.5-1.1 edges on SCAPE 003->004, 008->009,
  // 004->009), but sends each hand and foot onto its mirror image (rigidity 0.11-0.14 edges worse).
  // Mean D_grd at weight 0 / 10 / 20 / 40 (NOTES.md section 40): SCAPE 18.21 / 9.18 / 7.09 / 7.11,
  // TOPKIDS 17.80 / 12.55 / 12.55 / 12.55, SCAPE with 3 tunnels (with the flip check at 0.5 under
  // noise) 28.02 / 20.43 / 12.08 / 14.13, SHREC'19 8.91 / 6.82 / 6.87 / 10.67, TOSCA 7.46 / 7.24 /
  // 7.24 / 7.10, FAUST 2.39 / 2.43 / 2.43 / 2.43.
  double rigidity_weight = 20;
  // The rigidity tells which extremity goes where, not where exactly: it ranks classes of candidates
  // whose extremities' images all lie within this many target sampling radii of their class founder's,
  // and within a class the lowest distortion wins (selection.h; 0: every candidate its own class).
  // Right candidates of one class lie within 1.2 radii of each other (the shortcut pair against
  // shape44), a swapped extremity 4-10 radii away (NOTES.md section 41).
  double rigidity_class_radii = 2.0;
  // Within the winning class, the member with the lowest polished distortion plus this weight times
  // (1 - its dense map's orientation agreement), in target mean edges, wins (selection.h; 0: the
  // lowest distortion, as before session 22). A member may fold a part between the extremities (SCAPE
  // 003->004: the torso mirrored front to back, orientation 0.57, against 0.73 for the right torso
  // 0.25 edges higher). Sample error of the winner by weight over SCAPE 0 / 3 / 5 / 8 / 12: 5.22 / 4.90
  // / 4.78 / 4.78 / 4.78 edges (NOTES.md section 51).
  double class_orientation_weight = 5.0;
  // The same where the Euler characteristics or the boundary loops differ. There the polished
  // distortion carries the noise's shortcuts, and the rigidity, which is local, is the better judge
  // between placements of one class: by classes TOPKIDS went 12.62 -> 12.75 (kid04 4.84 -> 6.47),
  // SCAPE with 3 tunnels 15.84 -> 16.04, though the shortcut set gained (3.44 -> 2.59). So by default
  // every candidate is its own class there (NOTES.md section 41).
  double rigidity_class_radii_under_noise = 0.0;
  // Where the Euler characteristics differ, rank the selection's candidates by the side of the polished
  // distortion that shortcuts do not reach (sided_distortion, polish.h) instead of both sides.
  bool sided_distortion_under_noise = false;
  // Where the Euler characteristics differ and one shape has more handles (2C - chi - B, twice the
  // genus, is larger: a hole is no handle), the winner's polished samples are polished once more with the shortcut cap of
  // polish.h (the shape with more handles is the noisy one), and the dense map
  // ignores, for each vertex, the anchors the noise shortened (dense_map.h). A shortcut only shortens
  // distances on its shape, so at cap 0 a pair longer on the clean shape costs nothing: on SCAPE with 3
  // tunnels the truth then scores 0.00040 against the wrong map's 0.00076 (plainly 3.38 against 2.54
  // edges: the map "is the better isometry"). The one-sided objective moves the images slowly, hence
  // 60 sweeps; caps above 0 (0.25, 0.5 sampling radii) left 001->002 where it was (10.9). SCAPE with
  // 3 tunnels 12.6 -> 11.9 mean D_grd, 8.7 -> 2.9 % unmatched; TOPKIDS 13.0 -> 14.1, 13.9 -> 5.9 %;
  // the shortcut set 3.44 -> 2.44, 4.6 -> 0.7 % (NOTES.md section 46).
  bool shortcuts_under_noise = true;
  double shortcut_cap_radii = 0.0;
  int shortcut_sweeps = 60;
  // Stage 5f (not in the paper): once the selection is over, the winner's samples are polished again
  // with the HKS prior of polish.h (PolishOptions::hks_weight), for `hks_sweeps` sweeps (with the
  // shortcut stage's one-sided objective where that runs). SCAPE 6.09 -> 5.02 mean D_grd, FAUST 2.31
  // -> 2.00, TOSCA 7.60 -> 5.64 (michael 16.2 -> 9.3), SHREC'19 4.23 -> 4.18, at weight 0.4 (0.1: SCAPE
  // 5.68, 0.8: 5.83 with the prior in every polishing). Only the winner: with the prior in every
  // candidate's polishing the TOSCA cat's selection went wrong (14.4 -> 53.2) and SHREC'19 lost
  // (4.23 -> 4.60; NOTES.md section 48). 0: off.
  double hks_prior = 0.4;
  int hks_sweeps = 10;
  // Stage 5f also where the two shapes are not homeomorphic (off): a tunnel's mouths and a glued
  // contact change the HKS around them, and the prior moved right maps off (SCAPE with 3 tunnels
  // 11.9 -> 12.7: 000->001 3.10 -> 5.78, 001->002 3.64 -> 6.07; TOPKIDS 14.1 -> 14.6).
  bool hks_prior_under_noise = false;
  // The same prior in the dense map's local refinement (DenseOptions::refine_hks_weight), wherever
  // stage 5f ran (not in the paper). Each set with `bench SET -- --dense-hks-prior W`, W = 0 / 0.1 /
  // 0.2: SCAPE 5.02 / 4.92 / 4.90, FAUST 2.00 / 1.94 / 1.94, TOSCA 5.63 / 5.46 / 5.39, SHREC'19 4.18 /
  // 4.18 / 4.24 (its meshes' connectivities differ, and so do their HKS at the truth), lion-cat 3.30 -> 3.52 at 0.2
  // (NOTES.md section 49). 0: off.
  double dense_hks_prior = 0.1;
  // Stage 5g (not in the paper): fine anchors for the dense map's local refinement. The N samples
  // are continued by farthest points up to `fine_anchors` points on the source; each new one is placed
  // against the winner's polished samples (Eq. 10, L1) and then all of them are polished together as
  // in stage 5f (the same fold guard and HKS prior), for at most `fine_sweeps` sweeps. The local
  // refinement of the dense map then re-places each image against its `fine_refine_anchors` nearest
  // fine anchors instead of its 16 nearest samples. The dense error follows the error of the nearest
  // anchors (NOTES.md sections 22 and 49); pinned by their own near neighbours, 300 points fit the
  // local shape where 50 spread over the body fit it only on average. SCAPE 4.92 -> 4.13 mean D_grd,
  // FAUST 1.94 -> 1.73, TOSCA 5.46 -> 4.62 (michael 8.86 -> 6.48), SHREC'19 4.18 -> 3.92, for about
  // half a second to a second a SCAPE pair (NOTES.md section 50). 0 = off.
  int fine_anchors = 300;           // SCAPE's five hardest pairs: 150 / 300 / 600 points 5.16 / 5.22 / 5.25 (Jacobi, 5 sweeps)
  int fine_sweeps = 30;             // 10 / 20 / 30 sweeps: 5.01 / 4.96 / 4.93 on those pairs
  double fine_radius = 1.0;         // the sweeps' ball, target sampling radii (of the N samples); 2: 5.25 (1: 5.22)
  // Sigma of the fine polishing's pair weights, in the N samples' sampling radii: nearer points weigh
  // more. 0.3 / 0.5 / 1: 4.99 / 4.91 / 4.93 on the five pairs.
  double fine_weight_radii = 0.5;
  // The even and the odd points move in turn (PolishOptions::alternate_halves): 300 points moved all at
  // once overshoot together and were still moving after 30 sweeps (140 of them in the last), at 2.4 s
  // a pair; in turn, 1.3 s, and 4.84 against 4.88 on the five pairs.
  bool fine_alternate = true;
  int fine_refine_anchors = 24;     // 8 / 16 / 24 nearest fine anchors: 5.07 / 4.96 / 4.93 on the five pairs
  // The HKS prior of the fine polishing, where stage 5f ran (0 = none). On SCAPE's five pairs 0 / 0.2 /
  // 0.4 / 0.6: 5.88 / 5.09 / 4.84 / 4.99 (without the prior the 300 points slide together as the 50 did, section 48);
  // lion-cat, two animals whose HKS disagree at the truth, 2.73 / 3.06 / 3.77 (NOTES.md section 50).
  double fine_hks_prior = 0.4;
  // Stage 5g also where the two shapes are not homeomorphic. There stage 5f does not run, so the fine
  // points are polished without the HKS prior (one-sided, as stage 5e polishes the samples), and the
  // fine refinement has no shortcut masks. Measured anyway: SCAPE with 3 tunnels 11.90 -> 11.10 (10 of
  // 12 pairs gain), TOPKIDS 14.14 -> 13.92 (the right pairs gain: kid07 3.63 -> 2.90, kid08 4.85 ->
  // 3.93), shortcut 2.44 -> 2.08.
  bool fine_under_noise = true;
  RigidityOptions rigidity;
  int select_sweeps = 10;           // polishing sweeps per candidate (below max_sweeps: a screening)
  // Reflected twins (chirality.h): each finalist also rebuilt from its triplet alone, every sample on
  // its own side of the triplet. FAUST mean D_grd 24.6 -> 8.6, TOSCA 22.5 -> 11.2, SCAPE 18.3 -> 19.3
  // (NOTES.md section 19).
  bool reflected_twins = true;
  double twin_chirality_min = 0.2;  // chirality magnitude a seed of a twin needs
  // With reflected_twins: a finalist whose reflected twin still reverses the orientation (so its
  // brute-force triplet is wrong: a twin through a right triplet keeps it) also gets a twin rebuilt
  // from three of its own robust matches, the better half by distortion spread widest (not in the
  // paper; NOTES.md section 39). FAUST 007->019: 49.0 -> 3.0 (its triplet holds an extremity 29 edges
  // off), FAUST 6.97 -> 2.39; SCAPE, TOSCA and SHREC'19 keep their maps. Where the pair is not
  // homeomorphic most reflected twins fail and TOPKIDS loses (17.80 -> 18.69, kid03 15 -> 31, 40 %
  // more time), so by default only homeomorphic pairs get them.
  enum class TrustedTwins { Never, WhenHomeomorphic, Always };
  TrustedTwins trusted_twins = TrustedTwins::WhenHomeomorphic;
  // The winner's polished samples, where two images far apart in the source share a place on the
  // target (a fold, polish.h), are polished once more with the fold guard before the dense map. Not
  // in the paper; only the final map is affected, never the selection (NOTES.md section 30).
  bool fold_guard = true;
  // Mirror folds (polish.h): where two far samples still share an image and the HKS cannot tell which
  // is wrong (mirror partners: both hind paws of the TOSCA cat on the right one), each in turn is sent
  // away and the samples are polished again; the lower objective decides.
  bool mirror_folds = true;
  int mirror_fold_rounds = 2;
  // Stage 6 (not in the paper, nonrigid_icp.h): the dense map refined by deforming the source onto the
  // target as rigidly as possible, each matched vertex then taking the target vertex nearest its
  // deformed place.
  NonrigidIcpOptions nonrigid;
  // Stage 6 as the selection's last word (not in the paper): where the selection's runner-up class
  // (selection.h) has a key within this many target mean edges of the winner's, its candidate is
  // finished too (stages 5b-6), and the lower final objective of stage 6 (ARAP energy plus pulls, per
  // vertex) wins. The polished distortion and the extremities' rigidity judge samples; stage 6 judges
  // the whole dense map, which must bend the source far from rigid where it sends a part to the wrong
  // place. 0 = off. Over 89 pairs run with both classes (SCAPE, FAUST, TOSCA, SHREC'19, the shortcut
  // set, both remeshed sets, three tunnel draws), the lower objective went with the better map on 65
  // of the 69 where the two differ; against it: bodies turned round 1.1-1.7 edges behind (SCAPE
  // 008->009 with tunnels) and one pair of two wrong maps. Within 1 edge it changes SCAPE with tunnels
  // (three draws) 3.35 -> 2.72 and TOSCA-remeshed 2.00 -> 1.65, and no pair for the worse (NOTES.md
  // section 68). Not where stage 6 has robust weights (under noise; see nonrigid_robust_strain_under_noise).
  // The rival's stage 6 runs against the winner's and stops once it clearly cannot win
  // (nonrigid.stop_margin).
  double rival_gap = 1.0;
  // ... unless the runner-up only swaps symmetric extremities of the winner (symmetric_pairs on the
  // source, each swapped image within this many target sampling radii of its partner's, every other
  // within as many of its own): a body turned round deforms nearly rigidly too, and the key's
  // rigidity judges it instead.
  double rival_flip_radii = 2.0;
  // ... and only between two dense maps that each leave at most this share of the source unmatched
  // (else the winner stays: the rival is not finished, or its stage 6 not run). A dense map that
  // leaves most of the source unmatched is too thin a footing for stage 6 to judge a whole map by,
  // even from a filled-in start (NonrigidIcpOptions::fill_start): with the paper's dense map, SCAPE
  // 002->007 (76 % and 78 % unmatched) and the seed-1 tunnels' 004->005 (48 % and 40 %) went to the
  // wrong rival. The rivals that won rightly left at most 19.5 % (NOTES.md section 70).
  double rival_max_unmatched = 1.0 / 3.0;
  // Stage 0 (not in the paper, handles.h): where one shape has more handles than the other (2C - chi
  // - B, twice the genus), the excess is cut off that shape before anything else: a short loop round
  // each handle (a tunnel's tube, a glued contact's neck) cut and both sides capped, so that the two
  // shapes are homeomorphic again and no geodesic takes the shortcut. The map is reported in the
  // input's indices. SCAPE with 3 tunnels (three draws) 11.28 -> 3.35 mean D_grd, 34 of 35 pairs under 10;
  // TOPKIDS and the shortcut set: every cut refused by the spectral test below (NOTES.md section 63).
  bool cut_handles = true;
  HandleCutOptions handle_cut;
  // The cuts are kept only when they bring the spectral distance (handles.h: the mean |log ratio| of
  // the first handle_spectral_eigenvalues Laplacian eigenvalues at unit area) of the two shapes to at
  // most handle_spectral_distance and at least this share nearer (0: always kept). SCAPE with 3
  // tunnels, all 27 noisy sources: 0.08-0.24 -> 0.02-0.10, at least 40 % nearer; TOPKIDS, the 10 kids
  // with handles: 0.09-0.66 -> 0.07-0.51, kid14 44 % nearer but still at 0.34 (NOTES.md section 63).
  // Each pair against its own target (the 35 pairs of the three draws, session 39, NOTES.md section
  // 74): the shortest loops' cuts 29-92 % nearer. The 29 % is seed 3's 002->007, the pair whose clean
  // shapes lie farthest apart (0.084; cut 0.088), refused at 0.3 and matched on the uncut shape (5.85;
  // 4.39 cut). The TOPKIDS cuts that end within handle_spectral_distance come 14 % and 17 % nearer
  // (kid04, kid05). So 0.25, between the two (0.3 until session 39).
  double handle_spectral_gain = 0.25;
  // More handles than this to cut and the stage does not run: each round costs 100 Dijkstra runs and
  // a sort of the edges (topkids-highres: 11-16 handles at 55-60K vertices, 21 s a pair, every cut
  // refused; no TOPKIDS kid with 1-8 handles passed the spectral test either).
  int handle_max_cuts = 8;
  double handle_spectral_distance = 0.15;
  int handle_spectral_eigenvalues = 10;
  // Where the Euler characteristics differ, stage 6 weighs each edge of the source down by its strain
  // (NonrigidIcpOptions::robust_strain): a tunnel's tube must stretch from one part to the other, and
  // at full weight it pulls the two together. SCAPE with 3 tunnels (seed 1), its 8 right pairs: 4.80 ->
  // 4.43 at 0.5 (NOTES.md section 57). 0 = off.
  double nonrigid_robust_strain_under_noise = 0.5;
  std::function<void(const std::string&)> progress;  // one line per stage; empty = quiet
  // One line per candidate of the selection (each finalist's and twin's orientation agreement and
  // polished distortion): what `match --verbose` prints. Empty = none.
  std::function<void(const std::string&)> detail;
  // Names that errors about one shape start with (the command line passes the file names).
  std::string source_name = "source", target_name = "target";
};

// Seconds per stage (Section 4.10). `selection`: the flip check and the polishing of every finalist and
// twin (stage 5); `fine`: stage 5g's fine anchors; `dense`: the winner's other polishings and the dense
// map (4.7), which the paper's "dense" holds together with its selection; `nonrigid`: stage 6.
// `handles`: stage 0's cuts (0 where none ran). `rival`: stages 5b-6 of the candidate that lost the
// last word (MatchOptions::rival_gap; 0 where none was finished).
struct StageTimes {
  double handles = 0, laplacian = 0, eigen = 0, sampling = 0, brute = 0, sparse = 0, refine = 0, selection = 0, fine = 0, dense = 0, nonrigid = 0, rival = 0, total = 0;
};

// One candidate of the selection (stage 5): a refined finalist's dense map or its reflected or trusted
// twin, with what decided it. The report lists them, so that a wrong choice can be traced to the
// candidate that should have won (score its `polished` pairs against the truth).
struct SelectionCandidate {
  std::string what;           // "dense map of finalist 3", "reflected twin of finalist 3", ...
  std::size_t finalist = 0;   // index into the refined finalists (their order of refined D_iso)
  int sparse_candidate = -1;  // the sparse candidate (job) the finalist was refined from
  double orientation = 0;     // orientation agreement at the samples (the flip check)
  bool passes = false;        // keeps the orientation (and was polished): in the ranking
  double distortion = 0;      // polished distortion, target mean edges (0 if not polished)
  double rigidity = 0;        // extremity rigidity, target mean edges (0 if not scored)
  int rigidity_class = -1;    // its class in the final ranking (-1 if not ranked)
  double class_key = 0;       // that class's key (selection.h)
  bool wins = false;
  SparseMap polished;         // its polished samples (empty if not polished)
};

struct MatchResult {
  std::vector<int> map;                 // per source vertex: target vertex, -1 = unmatched
  std::vector<ScoredMap> brute;         // the c best brute-force maps (ascending D_iso)
  std::vector<ScoredMap> brute_geodesic;  // when both scorings run (brute_score): the c best by plain-geodesic D_iso
  int spare_extremities = 0;            // as used (0 unless the topology differs, by default)
  ExtremityRule extremity_rule = ExtremityRule::Farthest;  // as used for this pair
  bool ratio_filter = true;             // Eq. (11) as used for this pair (see ratio_filter_under_noise)
  std::array<int, 2> pinholes{};        // holes counted as closed on the source and the target (pinhole_edges)
  std::array<int, 2> spurs{};           // spurs not counted as boundary loops (pinhole_edges)
  double rigidity_class_radii = 0;      // as used for this pair (see rigidity_class_radii_under_noise)
  double orientation_threshold = 0.5;   // the flip check's threshold as used for this pair
  std::vector<std::string> candidate_labels;  // "brute 0".."brute c-1", "flip ..." per initialisation
  int sparse_rankings = 1;              // 2 where the finalists came from both rankings of the sparse maps
  unsigned winner_rankings = 0;         // the rankings that gave the winner its place: 1 plain geodesics, 2 reodesics
  int winner_candidate = -1;            // which initialisation produced the sparse map
  std::vector<SparseResult> sparse_candidates;  // every (initialisation, triplet) run, in job order
  std::vector<int> sparse_candidate_init;       // the initialisation of each candidate
  SparseResult sparse;                  // phi*_sparse before trim/recover/refine, with its triplet
  RefineResult refined;                 // after trim/recover/refine, with the final phi_robust
  double refined_distortion = 0;        // D_iso of the refined map (through the winner triplet)
  SparseMap dense_triplet;              // the winner triplet as used by the dense filters (refined)
  SparseMap anchors;                    // phi'_robust of Section 4.7 (repeats kept), or the polished samples
  PolishResult polished;                // the winner's polished samples (empty when polishing is off)
  int folds = 0;                        // fold pairs among them before the fold guard (polish.h)
  int mirror_folds = 0;                 // mirror folds undone (polish.h)
  bool hks_prior_on = false;            // stage 5f ran (MatchOptions::hks_prior)
  PolishResult fine;                    // stage 5g's fine anchors, polished (empty when it did not run)
  int handles_side = 0;                 // stage 0: +1 / -1 the source's / target's handles were cut; 0: none
  std::vector<double> handle_loops;     // stage 0: each cut loop's length, in that shape's mean edge lengths
  std::vector<double> handle_spectral;  // stage 0: the spectral distance before and after the cuts (kept or not; empty if none was cut)
  // Stage 0 with candidate loops (HandleCutOptions::candidates): the distance after the shortest loops'
  // cuts, which decided that the shape is cut, when the candidates' cuts replaced them; else -1.
  double handle_shortest_spectral = -1;
  int shortcut_side = 0;                // +1 / -1: the source / target taken as noisy, shortcut stages run; 0: not
  DenseResult dense;                    // stage 4.7's dense map (before stage 6) and its statistics
  int nonrigid_moved = 0;               // stage 6: matched vertices whose image it changed
  std::string nonrigid_start;           // stage 6: the winning start ("rigid", "map"; empty if it did not run)
  double nonrigid_energy = 0, nonrigid_other_energy = 0;  // stage 6: the objective at the end of the winning start and of the other (0 with one start)
  int nonrigid_iterations = 0, nonrigid_other_iterations = 0;  // stage 6: each start's iterations (fewer where it was stopped early)
  std::vector<double> nonrigid_trace;   // stage 6: the lowest objective at each checkpoint (NonrigidIcpResult::trace)
  bool nonrigid_stopped = false;        // stage 6: stopped early against the other candidate's trace (a rival that lost)
  // Stage 6 both ways (NonrigidIcpOptions::backward_iterations): the backward run's iterations and
  // objective, and the matched vertices whose image the mean of the two places changed (0: not run).
  int nonrigid_backward_iterations = 0, nonrigid_backward_moved = 0;
  double nonrigid_backward_energy = 0;
  // The selection's runner-up where it was finished too (MatchOptions::rival_gap; `rival_what` empty
  // otherwise): how much higher its class key was, both stage-6 objectives, and whether it won.
  std::string rival_what;
  // The rival's energy is where its stage 6 ended: at a checkpoint, where it stopped early
  // (NonrigidIcpOptions::stop_margin), or at the end.
  double rival_key_gap = 0, rival_energy = 0, leader_energy = 0;
  int rival_iterations = 0;
  bool rival_won = false, rival_stopped = false;
  // Each one's unmatched source vertices in its dense map, before stage 6 (stage 6 starts from the
  // matched ones only); -1 where the rival was not finished.
  int leader_unmatched = -1, rival_unmatched = -1;
  // The last word was not spoken: one of the two dense maps left more than
  // MatchOptions::rival_max_unmatched unmatched (the winner's: the rival was not finished).
  bool rival_skipped = false;
  double orientation = 0;               // orientation agreement of the dense map at the samples (polished)
  double orientation_before_polish = 0;
  bool twin = false;                    // the winner is a finalist's reflected twin
  bool trusted_twin = false;            // ... rebuilt from the finalist's own robust matches (trusted_twins)
  bool trusted_twins = false;           // trusted twins were tried for this pair
  double extremity_rigidity = 0;        // the winner's (rigidity.h; 0 unless rigidity_weight > 0)
  std::vector<SelectionCandidate> selection;  // every candidate the selection considered, in order
  std::size_t polish_rows = 0;          // Dijkstra rows computed by all polishing runs (their main cost)
  std::vector<double> heat_times;
  StageTimes times;
  int source_vertices = 0, target_vertices = 0;
  // Input vertices joined to a coincident one before matching (weld.h); their map entries are their
  // welded vertex's, and the sample pairs above name the lowest input vertex of each welded one.
  int welded_source = 0, welded_target = 0;
};

// Throws InvalidInputError for shapes the method cannot serve (fewer vertices than samples, no area).
MatchResult match(const Mesh& source, const Mesh& target, const MatchOptions& options = {});

// The report of `reodesic match --report`: parameters, brute-force, sparse and robust maps as vertex
// pairs with their D_iso, unmatched count and stage times (Section 4.10).
nlohmann::json match_report(const MatchResult& result, const MatchOptions& options);

}  // namespace reodesic
