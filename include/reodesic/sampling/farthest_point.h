#pragma once
// Farthest-point sampling [Eldar et al. 1997] on the edge graph (Section 4.5) and the average geodesic
// distance descriptor (AGD, Hilaga et al. 2001; Section 4.9).
#include <vector>

#include <Eigen/Core>

#include "reodesic/geodesic/dijkstra.h"

namespace reodesic {

struct SamplingOptions {
  int num_samples = 50;  // N = 50 (Section 4.5)
  int seed_vertex = 0;   // the "arbitrary" initial vertex; the first sample is the vertex farthest from it
  // Taken as the first samples, in this order (e.g. the extremities of agd_extremities()); the
  // farthest-point rule continues from them. Vertices outside the seed's component are skipped.
  std::vector<int> first;
};

// Returns the samples in order (table.sources) with their geodesic table. The first sample is the
// vertex farthest from options.seed_vertex, each next one the vertex farthest from all chosen so far,
// so the first few land on extremities. Ties break towards the lower vertex index (deterministic).
// Only the connected component of the seed vertex is sampled (vertices of other components are
// unreachable). Throws InvalidInputError when that component has fewer vertices than num_samples.
GeodesicTable farthest_point_sampling(const EdgeGraph& graph, const SamplingOptions& options = {});

// The extremities as the local maxima of AGD: vertices whose AGD is the largest within geodesic
// distance `radius` (ties to the lower index), by descending AGD, at most `count` of them. Not the
// paper's rule (its first M farthest-point samples): a tunnel or a glued contact shortens the distances
// to a limb, and farthest-point sampling then skips its tip for a point on the torso, while the tip
// stays a local maximum of AGD (NOTES.md section 23).
// by_persistence: ranked by their persistence (agd_persistence) instead, ties by AGD.
// tip_radius > 0: a maximum with a handle through its geodesic ball of that radius (ball_fronts) is
// no tip and is passed over: the middle of a tunnel's tube (a bridge between two parts) is a local
// maximum of AGD, as far from everything as a tip is, but its ball is a piece of tube whose two ends
// meet again outside it.
std::vector<int> agd_extremities(const EdgeGraph& graph, const Eigen::VectorXd& agd, int count, double radius,
                                 bool by_persistence = false, double tip_radius = 0.0);

// The fronts of the geodesic ball of `radius` around `center`: the connected components (in the edge
// graph) of the vertices outside the ball with a neighbour inside it, counting only those of at least
// `min_size` vertices; and how many connected parts of the outside of the ball they lie in. A ball
// that is a disc (round a tip, or anywhere a disc fits, also round a hole of the mesh) has one front;
// a ball across a limb (a bump on an arm, the base of the fingers) one front for each part it cuts
// off; a ball across a tube whose ends meet again outside it (a tunnel, a handle) two fronts in one
// part: fronts - outside_parts counts the handles through the ball. One over the whole component: none.
struct BallFronts {
  int fronts = 0;
  int outside_parts = 0;
  int handles() const { return fronts - outside_parts; }
};
BallFronts ball_fronts(const EdgeGraph& graph, int center, double radius, int min_size = 3);

// The 0-dimensional persistence of each vertex in the superlevel sets of AGD (Edelsbrunner et al.
// 2002): sweeping the vertices from the largest AGD down, a local maximum (in the one-ring) starts a
// component, and when two components meet at vertex v the one with the lower maximum ends there; its
// maximum's persistence is AGD(max) - AGD(v). A limb's tip lasts until its limb meets the torso; a
// bump on a limb ends at once. The maximum of each connected component gets infinity, every other
// vertex 0.
Eigen::VectorXd agd_persistence(const EdgeGraph& graph, const Eigen::VectorXd& agd);

// AGD per vertex estimated from the samples: mean of g(s, v) over the table's rows (unreachable rows
// ignored; kUnreachable if none reach v).
Eigen::VectorXd average_geodesic_distance(const GeodesicTable& table);

}  // namespace reodesic
