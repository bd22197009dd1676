#pragma once
// Cutting the topological noise out of the geodesics (not in the paper; NOTES.md section 36). A shortcut
// tunnel or a glued contact is a handle whose shortest non-contractible loop is short. Its geodesics
// run through it, which is what the paper's reodesics work round (Section 4.2). Here the handle is cut
// instead: a thin geodesic ball that wraps it (an annulus, whose two boundary loops stay connected
// outside it) is split down the middle, and the edges across the split leave the edge graph. Dijkstra
// on the cut graph then gives the distances of the shape without the handle.
//
// Which rings: the thinnest first, as topological noise removal does (Guskov and Wood 2001, "Topological
// noise removal"; Wood et al. 2004, "Removing excess topology from isosurfaces": the shortest
// non-separating loops are the handles to cut). Thinness alone cannot tell a tunnel's tube from the
// wrist of the hand it leaves (both rings are non-separating and homologous); on the generated SCAPE
// tunnels the tubes are the thinnest rings. Judging the rings against the other shape instead (the
// distribution of geodesic distances, of AGD, the extremities' brute-force distortion, the first
// match's samples) was measured and did not find the tubes (NOTES.md section 36).
#include <utility>
#include <vector>

#include "reodesic/core/mesh.h"
#include "reodesic/geodesic/edge_graph.h"

namespace reodesic {

struct HandleCutOptions {
  // Radii of the candidate balls, in mean edge lengths: a ring is found at the smallest radius step at
  // which the ball round some vertex stops being a disc (the generated SCAPE tubes: 6-8 edges).
  double min_radius_edges = 2;
  double max_radius_edges = 12;
  double radius_step_edges = 1;
  int max_candidates = 64;  // distinct rings kept, thinnest first
};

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
  std::vector<HandleRing> rings;           // the cuts taken, thinnest first
  std::vector<std::pair<int, int>> edges;  // all their edges
  int candidates = 0;                      // rings found
};
// Up to `count` rings of `noisy` cut, thinnest first; a ring that would disconnect the graph once the
// earlier ones are cut (homologous to one of them) is skipped.
HandleCut cut_handles(const Mesh& noisy, const EdgeGraph& graph, int count, const HandleCutOptions& options = {});

}  // namespace reodesic
