#pragma once
// Synthetic topological noise (project issue #4): shortcut tunnels and glued contacts between surface
// regions that are close in space but far apart along the surface, like the hand-to-hip and
// knee-to-knee shortcuts of the paper's SCAPE-with-tunnels and TOPKIDS experiments (Section 5). The
// result comes with its ground truth to the input, so any data set can be given known noise.
#include <string>
#include <utility>
#include <vector>

#include "reodesic/core/mesh.h"

namespace reodesic {

struct PerturbOptions {
  int tunnels = 0;    // K: shortcut tubes to add, each raising the genus by one
  int glue = 0;       // K: glued contacts to add (a band with no new vertices), each raising the genus by one
  unsigned seed = 1;  // picks the sites among the candidates: the same seed gives the same output
  // Radius of the hole cut on each side, in mean edge lengths: the hole is the smallest star of face
  // rings around the site whose boundary loop reaches this far from the site.
  double disc_radius = 2.0;
  // A site is a pair of vertices a, b with g(a, b) >= min_ratio * |a - b| (g: Dijkstra on the edge
  // graph): close in space, far along the surface.
  double min_ratio = 4.0;
  // Largest gap |a - b| of a site, in mean edge lengths; glue sites must be closer than glue_max_gap.
  double max_gap = 25.0;
  double glue_max_gap = 8.0;
  // The two sides must face each other: n_a . (b - a) / |b - a| and n_b . (a - b) / |a - b| are at least
  // this (vertex normals, consistently oriented input assumed), and the open segment a-b must not cross
  // the surface.
  double min_facing = 0.3;
  // Chosen sites keep at least this Euclidean distance (mean edge lengths) from each other's ends.
  double min_separation = 12.0;
  // Candidate site ends: this many vertices spread by Euclidean farthest-point sampling; each is
  // paired with its nearest valid partner among all vertices.
  int candidates = 400;
};

struct PerturbResult {
  Mesh mesh;
  // Lines "i j": vertex i of OUT is vertex j of IN, in increasing i. Every vertex of IN keeps its index
  // and position in OUT; the lines list those that some face of OUT still uses (the hole interiors
  // become unreferenced vertices, and IN's own unreferenced vertices are left out). Tube vertices,
  // appended after IN's, have no line.
  std::vector<std::pair<int, int>> truth;
  // The chosen sites (a, b): vertex a of one side, vertex b of the other; tunnels first, then glue.
  std::vector<std::pair<int, int>> sites;
};

// Adds options.tunnels tunnels and options.glue glued contacts to `in`.
//
// Tunnel: a hole is cut on each side of a site by removing a small disc of faces (options.disc_radius)
// and the two boundary loops are joined by a tube: a few rings of new vertices, as many as the first
// loop has, along a Hermite curve leaving each side along its normal, zipped to the loops by arc length.
// Glue: the two holes' loops are zipped directly to each other by one band of triangles, with no new
// vertices: the regions fuse across the gap (chosen over merging vertex pairs, which cannot keep the
// mesh manifold when the loops differ in length, and which would move original vertices).
//
// Sites are drawn at random (options.seed) from the candidates, favouring short gaps (weight inversely
// proportional to the squared gap); glue draws only from those closer than glue_max_gap. If `in` is a closed, consistently oriented manifold, so is the result, with its genus
// raised by tunnels + glue (each site lies within one connected component). The tube is not checked
// against the rest of the surface beyond the segment between the site's ends.
//
// Throws InvalidInputError for negative counts, an empty mesh, or when fewer sites than requested
// exist (a sphere or any convex shape has none), naming how many were found and why.
PerturbResult perturb(const Mesh& in, const PerturbOptions& options);

// Options from a spec "tunnels=K,glue=K,seed=S" (any subset, any order; also radius=R, ratio=X,
// gap=G, glue_gap=G, in the units of PerturbOptions), as `reodesic bench --perturb` takes it. Throws
// InvalidInputError naming the bad item.
PerturbOptions parse_perturb_spec(const std::string& spec);

// Truth of a perturbed source: with out_to_in lines "o i" (PerturbResult::truth) and a data set's
// lines "i j" (source vertex i corresponds to target vertex j), the lines "o j", in the order of
// `truth`, each line once per matching o. Lines whose source vertex left the surface are dropped.
std::vector<std::pair<int, int>> compose_truth(const std::vector<std::pair<int, int>>& out_to_in,
                                               const std::vector<std::pair<int, int>>& truth);

}  // namespace reodesic
