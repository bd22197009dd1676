#pragma once
// Geodesics g(.,.) as Dijkstra distances on the edge graph (Section 4.2, METHOD-NOTES "Geodesics g"):
// one run per source, kept as a sources by #V table with predecessor trees for the shortest paths. No
// #V by #V table is ever formed.
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "reodesic/geodesic/edge_graph.h"

namespace reodesic {

inline constexpr double kUnreachable = std::numeric_limits<double>::infinity();

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Single-source Dijkstra. Unreachable vertices (other components) get kUnreachable. If `stop_after`
// is non-empty the run stops as soon as all of those vertices are settled; distances of vertices not
// yet settled are then kUnreachable. `predecessor`, if given, is resized to #V (-1 at the source and
// at unreached vertices).
std::vector<double> dijkstra(const EdgeGraph& graph, int source, std::span<const int> stop_after = {},
                             std::vector<int>* predecessor = nullptr);

// Distances from the nearest of several sources at once (a multi-source Dijkstra, binary heap). If
// `nearest` is given it is resized to #V and holds, per vertex, the source it was reached from (-1
// where none reaches it); ties go to the source settled first.
std::vector<double> dijkstra_from_set(const EdgeGraph& graph, std::span<const int> sources, std::vector<int>* nearest = nullptr);

// The vertices within geodesic distance `radius` of `center` (Dijkstra stopped at the radius), in
// ascending vertex order. The ball is small: no #V-sized array is allocated per call.
std::vector<int> geodesic_ball(const EdgeGraph& graph, int center, double radius);

struct GeodesicTable {
  std::vector<int> sources;  // N source vertices, row r of the tables belongs to sources[r]
  RowMatrixXd dist;          // N by #V geodesic distances g(sources[r], v); kUnreachable if none
  RowMatrixXi pred;          // N by #V Dijkstra predecessor of v towards sources[r] (-1 at the source)

  int num_sources() const { return static_cast<int>(sources.size()); }
  // Vertices of the shortest path from sources[row] to v, both included, source first. Empty when v
  // is unreachable.
  std::vector<int> path(int row, int v) const;
};

// Mean over the table's samples of the distance to the nearest other sample: the sampling radius
// sigma of Eq. 12 (0 when no sample reaches another).
double sampling_radius(const GeodesicTable& table);

// One Dijkstra per source, in parallel (deterministic: each row is written by one task).
GeodesicTable geodesic_table(const EdgeGraph& graph, std::span<const int> sources);

// Appends one row (for a new source) to the table. Each call copies the table (Eigen cannot reserve),
// so farthest-point sampling, which knows N up front, fills a preallocated table instead.
void append_source(GeodesicTable& table, const EdgeGraph& graph, int source);

// Barycentric geodesic estimate between two arbitrary vertices (Eqs. 12-13, Section 4.8): each vertex
// is tied to its three nearest samples r1..r3 with weights exp(-g(r_i, v) / sigma), normalised to sum
// to 1, sigma = the sampling radius (mean distance from each sample to its nearest other sample); then
// g(v, v') = sum_i w_i(v) g(r_i, v').
class BarycentricGeodesic {
 public:
  explicit BarycentricGeodesic(const GeodesicTable& table);
  double operator()(int v, int v_prime) const;
  double sigma() const { return sigma_; }
  // Row indices (into table.sources) of the three representative samples of v, and their weights.
  const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& representatives() const { return rep_; }
  const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& weights() const { return weight_; }

 private:
  const GeodesicTable* table_;
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> rep_;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> weight_;
  double sigma_ = 0.0;
};

}  // namespace reodesic
