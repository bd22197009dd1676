#pragma once
// Cutting the topological noise out of the geodesics (not in the paper; NOTES.md section 36). A shortcut
// tunnel or a glued contact is a handle whose shortest non-contractible loop is short. Its geodesics
// run through it, which is what the paper's reodesics work round (Section 4.2). Here the handle is cut
// instead: a thin geodesic ball that wraps it (an annulus, whose two boundary loops stay connected
// outside it) is split down the middle, and the edges across the split leave the edge graph. Dijkstra
// on the cut graph then gives the distances of the shape without the handle.
//
// Rings alone do not say which one is the noise: round a tunnelled wrist, the wrist itself is a
// non-separating ring too (the hand reaches the hip through the tube), and it may be thinner than the
// tube. So each candidate cut is judged against the other, cleaner shape: the cut is taken whose cut
// graph brings the distribution of the shape's geodesic distances closest to the clean shape's (the
// 1-Wasserstein distance between them, on unit-area shapes). Cutting the tube restores the lengths the
// tunnel had shortened; cutting the wrist leaves them short and lengthens the hand's way to its own arm.
// A cut is kept only if it brings the distributions closer; up to `count` cuts, greedily.
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "reodesic/core/mesh.h"
#include "reodesic/geodesic/edge_graph.h"

namespace reodesic {

struct HandleCutOptions {
  // Radii of the candidate balls, in mean edge lengths: a ring is found at the smallest radius at which
  // the ball round some vertex stops being a disc (SCAPE's generated tubes: 5-6 edges; NOTES.md 36).
  double min_radius_edges = 2;
  double max_radius_edges = 12;
  double radius_step_edges = 1;
  int max_candidates = 24;       // distinct rings judged per cut (thinnest first)
  int profile_samples = 24;      // farthest-point sources of the distance distribution on each shape
  int profile_bins = 512;
  // A cut is kept when it lowers the Wasserstein distance to the clean shape's distribution by at least
  // this share of the uncut one.
  double min_gain = 0.02;
};

// The distribution of geodesic distances on a unit-area shape: from `profile_samples` farthest-point
// sources to every vertex, weighted by vertex mass, as a histogram on [0, range].
struct DistanceProfile {
  double range = 0;
  std::vector<double> cdf;  // cumulative share per bin (ends at 1)
};
DistanceProfile distance_profile(const Mesh& mesh, const EdgeGraph& graph, const Eigen::VectorXd& mass,
                                 const HandleCutOptions& options, double range = 0);
// 1-Wasserstein distance between two profiles of the same range and bins: the area between the CDFs.
double profile_distance(const DistanceProfile& a, const DistanceProfile& b);

// A non-separating thin ring: the geodesic ball of `radius` round `center`, and the graph edges that
// split it between its boundary loops (each ball vertex goes to its nearest loop).
struct HandleRing {
  int center = -1;
  double radius = 0;                       // mesh units
  std::vector<std::pair<int, int>> edges;  // undirected, a < b
};
// Every vertex is a centre; a ball qualifies at the first radius step where its faces have Euler
// characteristic <= 0, two or more boundary loops of at least 3 vertices, and the first loop still
// reaches another outside the ball. Rings whose centre lies in the ball of a thinner one are dropped.
// Thinnest first, at most options.max_candidates.
std::vector<HandleRing> handle_rings(const Mesh& mesh, const EdgeGraph& graph, const HandleCutOptions& options);

// `graph` without the given undirected edges.
EdgeGraph without_edges(const EdgeGraph& graph, const std::vector<std::pair<int, int>>& edges);

struct HandleCut {
  std::vector<HandleRing> rings;           // the cuts taken, in order
  std::vector<std::pair<int, int>> edges;  // all their edges
  std::vector<double> distances;           // profile distance before any cut, then after each cut
  int candidates = 0;                      // rings found
};
// Up to `count` cuts of `noisy` (unit area, its edge graph and lumped masses) judged against
// `clean_profile` (distance_profile() of the clean shape, whose range the noisy profiles share).
HandleCut cut_handles(const Mesh& noisy, const EdgeGraph& graph, const Eigen::VectorXd& mass,
                      const DistanceProfile& clean_profile, int count, const HandleCutOptions& options = {});

}  // namespace reodesic
