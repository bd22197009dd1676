#pragma once
// Stage 6 (not in the paper): an extrinsic refinement of the dense map. The source is deformed onto
// the target, as rigidly as possible (ARAP, Sorkine & Alexa 2007) and pulled towards its images, in
// the manner of non-rigid ICP (Amberg et al. 2007): each iteration re-reads every source vertex's
// image as the nearest target vertex to its deformed place, with a compatible normal. Each matched
// vertex then takes the target vertex nearest its deformed place.
//
// Why: every earlier stage scores isometry, and on pairs that are not isometric (SCAPE's poses stretch
// by several percent, NOTES.md section 26) the isometric optimum slides images along the surface by a
// few edges, region by region. A deformation that keeps each part of the source nearly rigid resists
// such slides: a shift along a limb stretches the joints. Mean D_grd over SCAPE 3.85 -> 2.50, FAUST
// 1.69 -> 1.19, SHREC'19 3.80 -> 2.83 (NOTES.md section 57).
#include <vector>

#include <Eigen/Core>

#include "reodesic/core/mesh.h"

namespace reodesic {

enum class NonrigidStart { Rigid, Map, Both };

struct NonrigidIcpOptions {
  bool enabled = true;
  // Iterations of the deformation (one ARAP local/global step and one correspondence update each).
  // SCAPE's five hardest pairs: 40 / 80 / 160 / 320 iterations, mean D_grd 2.91 / 2.75 / 2.59 / 2.51
  // (4.14 before; NOTES.md section 57).
  int iterations = 160;
  // Weight of a vertex's pull to its image against its ARAP term, relative to the mean sum of its
  // edge weights: small, so that the deformation stays rigid and the images follow it, not the
  // reverse. 0.003 / 0.01 / 0.03 at 160 iterations: 3.21 / 2.59 / 3.11.
  double data_weight = 0.01;
  // Measured and not kept (NOTES.md section 57; the defaults switch them off): a schedule, the weight
  // falling geometrically from initial_data_weight (0: data_weight) to data_weight over `levels` equal
  // parts of the iterations (0.3 -> 0.01: FAUST 1.49 -> 1.20 but SCAPE's hard pairs 2.54 -> 3.31).
  double initial_data_weight = 0;
  int levels = 1;
  // A deformed vertex's image is among its 8 nearest target vertices, the first whose normal agrees
  // to at least this cosine and which lies within max_distance_edges target mean edges; else none
  // (the vertex keeps its place, with no pull).
  double normal_min = 0.5;
  double max_distance_edges = 4.0;
  // Where the deformation starts: the source rigidly aligned to the map (Procrustes), or its matched
  // vertices at their images with every rotation fitted to that, or both, the lower final objective
  // winning (NOTES.md section 57).
  NonrigidStart start = NonrigidStart::Both;
  // Also measured and not kept: a vertex with no such image pulled to the input map's image instead
  // of none (SCAPE's hard pairs 2.54 -> 3.27); an image required within map_reach_edges (> 0) target
  // mean edges of the input map's (8: 2.72).
  bool fallback_to_map = false;
  double map_reach_edges = 0;
  // Both starts from a complete map (session 36, NOTES.md section 70): each unmatched vertex of the
  // input map takes, for the start only, the image of its nearest matched vertex along the source's
  // edges. The rigid alignment is fitted to those images too, and at the map start the vertex sits at
  // its rigid place shifted as far as that matched vertex's. In the first iteration of both starts it
  // is pulled to the target vertex nearest that shifted place (session 37; pulled to the copied image,
  // a large unmatched part was crushed onto its rim: the paper's dense map on SCAPE 3.48 -> 3.26, on
  // SCAPE with tunnels 7.62 -> 7.57, the default level or better, NOTES.md section 71). The result
  // keeps it unmatched. Without it a dense map that leaves much of the source unmatched gives
  // both starts a poor footing: SCAPE 003->004 with the paper's dense map (71 % unmatched) ended at
  // 2.90e-5 from either start and lost stage 6's last word to a wrong map (D_grd 4.11 -> 53.3); with
  // it 1.06e-5, D_grd 1.62, and the wrong rival stops; that ablation row 8.91 -> 3.48. At the default:
  // TOSCA 2.91 -> 2.82, SHREC'19 2.68 -> 2.62, lion-cat 2.00 -> 1.97, FAUST 1.05 -> 1.07, TOPKIDS
  // 10.73 -> 10.74, SCAPE and the tunnels level. Measured against, on the paper's dense map: the
  // copied image as the map start's place (the part crushed onto its rim; 5.39), and the alignment
  // and first pulls from the matched vertices only (11.45). On the procedural figure the fill still loses
  // where most of it (84 % or more) is unmatched in one piece, and the session-37 pulls lose to the
  // copied ones on a small bent tip (6-14 % unmatched: 0.6-2.5 edges off against 0.04-1.05; NOTES.md
  // section 71). Also measured and not kept: the displacements interpolated harmonically over the
  // unmatched part instead of copied (no better on the figure, 3.31 / 7.50 on the two ablation rows).
  bool fill_start = true;
  // With fill_start: a filled-in vertex within this many source mean edge lengths of the matched
  // vertex it took its image from (along the source's edges) keeps that copied image as its first
  // pull; one farther out is pulled from its shifted place as above. Near the rim the copied image is
  // close to the truth, and it draws a small bent tip round the bend, where the tip's shifted place
  // lies off the arm. On the figure at 8 the arm's end of 14 % unmatched lands 0.09 edges off (0.61
  // at 0), and 23 of 27 planes end at or below the better of the two pulls. On the data it moves
  // nothing beyond the noise (session 38, 8 against 0, NOTES.md section 72): SHREC'19 2.586 -> 2.577,
  // TOPKIDS 10.719 -> 10.735, the three tunnel draws 2.709 -> 2.721 (seed 2's 007->008 4.09 -> 4.51),
  // lion-cat 1.940 -> 1.887, SCAPE, FAUST, TOSCA level; the paper's dense map on SCAPE 3.259 -> 3.275.
  // So the default stays 0: every filled-in vertex pulled from its shifted place.
  double fill_copied_edges = 0;
  // > 0: every 20 iterations each source edge's weight falls with its strain |(X_v - X_u) - R (P_v -
  // P_u)| / |P_v - P_u| as 1 / (1 + (strain / robust_strain)^2). The matcher sets it where the
  // topology differs (MatchOptions::nonrigid_robust_strain_under_noise); on SCAPE's five hardest
  // clean pairs and FAUST 0.5 gave 2.47 / 1.16 against 2.45 / 1.19.
  double robust_strain = 0;
  // > 0: a two-sided data term. Each iteration every target vertex also finds its nearest deformed
  // source vertex (normal as above, reach reverse_reach_edges), and each source vertex is pulled to the mean of its own
  // image and, weighted by this, the target vertices that chose it (the weight lambda stays, so the
  // matrix does too). One-sided, a part that the target's pose stretches may slide along the target's
  // surface, every vertex still on it; the target's side pulls the part's ends back over the target's
  // ends. 0 / 1 / 2 on SCAPE's six hardest pairs: 2.81 / 2.43 / 2.42; over the sets at 1, SCAPE 2.50 ->
  // 2.20, FAUST 1.19 -> 1.05, TOSCA 3.32 -> 2.91, SHREC'19 2.83 -> 2.66 (NOTES.md section 62). About
  // a third more time for the stage.
  double reverse_weight = 1;
  // The target's side: the farthest deformed source vertex a target vertex may pull, in target mean
  // edge lengths (the source's side has max_distance_edges). 2 / 4 / 8 / 16 on SCAPE's six hardest
  // pairs: 2.60 / 2.43 / 2.36 / 2.36. At 8 over the sets SCAPE 2.20 -> 2.12, TOPKIDS 12.47 -> 12.31,
  // shortcut 1.84 -> 1.82, SCAPE with tunnels (three draws) 11.38 -> 11.28; SHREC'19 2.66 -> 2.68,
  // FAUST and TOSCA level (NOTES.md section 62).
  double reverse_reach_edges = 8.0;
  // The early stop against a bar (a competing candidate's stage 6, NonrigidIcpResult::trace, passed
  // to nonrigid_icp): every checkpoint_every iterations each run's objective is taken, and from
  // iteration stop_from on a run whose objective lies more than stop_margin (a share) above the bar's
  // at the same iteration stops there: it is not going to win. Never between one call's own two
  // starts: the start at the map begins higher and often overtakes late (NOTES.md section 64). 0: never.
  // The matcher's rivals (MatchOptions::rival_gap) on 17 pairs of nine sets, the rival's lower start
  // against the winner's trace: the five that won lay at 0.61-1.06 of it at every checkpoint; of the
  // twelve that lost, eight lay 1.21-3.6 times as high at iteration 40 (the TOSCA centaur, FAUST,
  // FAUST-remeshed, two of TOSCA-remeshed, three tunnel pairs) and four within 0.96-1.14 (the TOSCA
  // cat, TOSCA-remeshed's cat0 -> cat1, lion-cat, TOPKIDS kid10; NOTES.md section 69). So 20 % from
  // iteration 40: the clear losers stop a quarter of the way, and no winner.
  int checkpoint_every = 10;
  int stop_from = 40;
  double stop_margin = 0.2;
  // Stage 6 both ways (nonrigid_both_ways below; session 39, NOTES.md section 75). > 0: after the
  // source's run, the target is deformed onto the source for this many iterations, started at the
  // forward run's inverse (each target vertex's nearest deformed source vertex) with its matched
  // vertices at their images; each matched source vertex then takes the target vertex nearest the
  // mean of its forward place and the place the backward run implies (the target positions of its 4
  // nearest deformed target vertices, weighted by 1 / distance), where the nearest of those lies within
  // backward_reach_edges source mean edges (else its forward place alone). The two runs deform
  // different meshes under different pulls, and their errors (the slides of section 60) differ: on
  // SCAPE's six hardest pairs one way 2.334, backward alone 2.075, the mean 2.012, every pair better;
  // with the backward run started at the dense map's inverse instead, 2.194; at 80 iterations 2.030.
  // Over the sets: SCAPE 2.12 -> 1.82, FAUST 1.07 -> 0.94, TOSCA 2.82 -> 2.42, SHREC'19 2.59 -> 2.52,
  // TOPKIDS 10.72 -> 10.25, SCAPE with 3 tunnels (three draws) 2.29 -> 1.95; stage 6 takes about 55 %
  // longer (SCAPE 2.7 -> 4.2 s a pair on two cores). 0: one way, as before session 39.
  int backward_iterations = 160;
  double backward_reach_edges = 2.0;
  // Rounds of both ways: each round after the first runs forward again from the last round's map
  // (the map start alone) and both ways on that. Measured on SCAPE's six hardest pairs only (session
  // 39, NOTES.md section 75): 1 / 2 rounds 2.014 / 1.818, a second round costing a whole stage 6
  // again; not yet over the sets, so 1.
  int backward_rounds = 1;
};

struct NonrigidIcpResult {
  std::vector<int> map;       // per source vertex: the target vertex nearest its deformed place, or -1 where the input map had -1
  Eigen::MatrixXd deformed;   // #V by 3: the source deformed onto the target
  int iterations = 0;
  double energy = 0;          // the objective at the end (ARAP energy plus pulls) per vertex
  bool started_at_map = false;  // the winning start (NonrigidStart::Both)
  double other_energy = 0;      // the other start's end (NonrigidStart::Both; 0 otherwise)
  int pulled = 0;             // source vertices with an image in the last iteration
  int moved = 0;              // matched vertices whose image changed
  int other_iterations = 0;   // the other start's iterations (fewer where it was stopped early)
  // The lowest objective among the live runs at each checkpoint (iterations checkpoint_every,
  // 2 checkpoint_every, ...): the bar for a competing candidate.
  std::vector<double> trace;
  bool stopped = false;       // the bar stopped every run: this candidate's stage 6 cannot win
  // nonrigid_both_ways: the backward run's iterations and objective, and the matched vertices whose
  // image the mean of the two places changed (0 where it did not run).
  int backward_iterations = 0;
  double backward_energy = 0;
  int backward_moved = 0;
};

// `map`: per source vertex, its target vertex or -1 (#V_source entries; else InvalidInputError). Both meshes in one frame of
// units (the matcher passes its unit-area copies); the source's faces must be wound consistently
// (normals). `bar`: another candidate's trace (NonrigidIcpResult::trace, from the same options), which
// this one's runs must stay near to go on (options.stop_margin); empty: none. Deterministic for any
// thread count.
NonrigidIcpResult nonrigid_icp(const Mesh& source, const Mesh& target, const std::vector<int>& map,
                               const NonrigidIcpOptions& options, const std::vector<double>& bar = {});

// Stage 6 both ways (NonrigidIcpOptions::backward_iterations): `forward` is nonrigid_icp(source,
// target, map, options); the result is a copy of it whose map (and `deformed`, now the mean places)
// take the backward run into account. Where the backward run cannot run (nothing matched, a failed
// factorisation, backward_iterations 0) or `forward` did not deform, `forward` unchanged.
// Deterministic for any thread count.
NonrigidIcpResult nonrigid_both_ways(const Mesh& source, const Mesh& target, const std::vector<int>& map,
                                     const NonrigidIcpResult& forward, const NonrigidIcpOptions& options);

}  // namespace reodesic
