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
// such slides: a shift along a limb stretches the joints. SCAPE's five hardest pairs, prototype: mean
// D_grd 4.14 -> 2.51 (NOTES.md section 57).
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
  // A schedule: the weight falls geometrically from initial_data_weight (0: data_weight) to
  // data_weight over `levels` equal parts of the iterations.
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
  bool fallback_to_map = false;   // no such image: pulled to the input map's image instead of none
  double map_reach_edges = 0;     // > 0: an image also lies within this many target mean edges (Euclidean) of the input map's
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
};

// `map`: per source vertex, its target vertex or -1 (#V_source entries). Both meshes in one frame of
// units (the matcher passes its unit-area copies); the source's faces must be wound consistently
// (normals). Deterministic for any thread count.
NonrigidIcpResult nonrigid_icp(const Mesh& source, const Mesh& target, const std::vector<int>& map,
                               const NonrigidIcpOptions& options);

}  // namespace reodesic
