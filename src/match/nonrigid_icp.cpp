#include "reodesic/match/nonrigid_icp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <fmt/core.h>
#include <nanoflann.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "reodesic/core/errors.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/spectral/laplacian.h"

namespace reodesic {
namespace {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;

template <typename F>
void for_each_vertex(int n, F f) {
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& range) {
    for (int v = range.begin(); v < range.end(); ++v) f(v);
  });
}

// The rotation nearest a 3 x 3 matrix (its polar factor), never a reflection.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d v = svd.matrixV();
  Eigen::Matrix3d r = v * svd.matrixU().transpose();
  if (r.determinant() < 0) {
    v.col(2) *= -1;
    r = v * svd.matrixU().transpose();
  }
  return r;
}

// The rotation part of `a` (the R maximising trace(R^T a)), by Mueller et al. 2016's iteration ("A
// robust method to extract the rotational part of deformations") warm-started from `r`: each step
// turns r about the axis that the columns of a pull it, until it stops. From the previous
// iteration's rotation a few steps suffice; the SVD (nearest_rotation) took 40 % of the stage.
Eigen::Matrix3d rotation_towards(const Eigen::Matrix3d& a, Eigen::Matrix3d r) {
  for (int step = 0; step < 8; ++step) {
    const Eigen::Vector3d omega = (r.col(0).cross(a.col(0)) + r.col(1).cross(a.col(1)) + r.col(2).cross(a.col(2))) /
                                  (std::abs(r.col(0).dot(a.col(0)) + r.col(1).dot(a.col(1)) + r.col(2).dot(a.col(2))) + 1e-12);
    const double angle = omega.norm();
    if (!(angle > 1e-6)) break;  // also stops on NaN
    r = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() * r;
  }
  return r;
}

// Edge weights of the ARAP energy: the cotangent weights (laplacian.h), floored at a small positive
// value so that the system stays positive definite on obtuse triangles.
struct Neighbourhoods {
  std::vector<int> offsets, neighbors;
  std::vector<double> weights;
  Eigen::VectorXd degree;  // sum of a vertex's weights
};

Neighbourhoods arap_neighbourhoods(const Mesh& mesh) {
  const Eigen::SparseMatrix<double> L = cotan_laplacian(mesh);  // column-major, symmetric
  Neighbourhoods nb;
  const int n = mesh.num_vertices();
  nb.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  nb.degree = Eigen::VectorXd::Zero(n);
  for (int v = 0; v < n; ++v) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, v); it; ++it) {
      if (it.row() == v) continue;
      const double w = std::max(-it.value(), 1e-3);
      nb.neighbors.push_back(static_cast<int>(it.row()));
      nb.weights.push_back(w);
      nb.degree[v] += w;
    }
    nb.offsets[static_cast<std::size_t>(v) + 1] = static_cast<int>(nb.neighbors.size());
  }
  return nb;
}

// Area-weighted vertex normals of `mesh` with its vertices at `X` (zero where a vertex has no face).
struct VertexFaces {
  std::vector<int> offsets, faces;
};

VertexFaces vertex_faces(const Mesh& mesh) {
  VertexFaces vf;
  vf.offsets.assign(static_cast<std::size_t>(mesh.num_vertices()) + 1, 0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ++vf.offsets[static_cast<std::size_t>(mesh.F(f, k)) + 1];
  for (std::size_t v = 1; v < vf.offsets.size(); ++v) vf.offsets[v] += vf.offsets[v - 1];
  vf.faces.resize(static_cast<std::size_t>(vf.offsets.back()));
  std::vector<int> fill(vf.offsets.begin(), vf.offsets.end() - 1);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) vf.faces[static_cast<std::size_t>(fill[static_cast<std::size_t>(mesh.F(f, k))]++)] = f;
  return vf;
}

Points vertex_normals(const Mesh& mesh, const VertexFaces& vf, const Points& X) {
  Points N(X.rows(), 3);
  for_each_vertex(static_cast<int>(X.rows()), [&](int v) {
    Eigen::RowVector3d n = Eigen::RowVector3d::Zero();
    for (int k = vf.offsets[static_cast<std::size_t>(v)]; k < vf.offsets[static_cast<std::size_t>(v) + 1]; ++k) {
      const int f = vf.faces[static_cast<std::size_t>(k)];
      const Eigen::RowVector3d a = X.row(mesh.F(f, 0)), b = X.row(mesh.F(f, 1)), c = X.row(mesh.F(f, 2));
      n += (b - a).cross(c - a);
    }
    const double length = n.norm();
    N.row(v) = length > 0 ? Eigen::RowVector3d(n / length) : Eigen::RowVector3d::Zero();
  });
  return N;
}

using TargetTree = nanoflann::KDTreeEigenMatrixAdaptor<Points, 3, nanoflann::metric_L2_Simple>;

// The first of the 8 points of `tree` nearest `query` that `acceptable(index, squared distance)`
// takes, or -1: the correspondence steps' fallback when the nearest point alone does not do.
template <typename Acceptable>
int first_acceptable_of_nearest(const TargetTree& tree, const double* query, Acceptable acceptable) {
  constexpr int kNearest = 8;
  std::array<Eigen::Index, kNearest> index{};
  std::array<double, kNearest> squared{};
  const auto found = tree.index->knnSearch(query, kNearest, index.data(), squared.data());
  for (std::size_t k = 0; k < found; ++k)
    if (acceptable(index[k], squared[k])) return static_cast<int>(index[k]);
  return -1;
}

// What both starts share: the source's edge weights, the target's k-d tree and normals, and the rigid
// motion that best carries the matched source vertices onto their images (Procrustes).
struct Prepared {
  Points P, Q;
  Neighbourhoods nb;
  VertexFaces source_faces;
  Points target_normals;
  double target_edge = 0;
  std::unique_ptr<TargetTree> tree;  // over Q
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  Points aligned;                    // the source moved by R0 and the shift
};

// Empty (no tree) when there is nothing to deform: no faces, no target, fewer than three matches.
std::unique_ptr<Prepared> prepare(const Mesh& source, const Mesh& target, const std::vector<int>& map) {
  const int n = source.num_vertices();
  if (n == 0 || source.num_faces() == 0 || target.num_vertices() == 0) return nullptr;
  auto prep = std::make_unique<Prepared>();
  prep->P = source.V;
  prep->Q = target.V;
  const Points& P = prep->P;
  const Points& Q = prep->Q;
  Eigen::RowVector3d cp = Eigen::RowVector3d::Zero(), cq = Eigen::RowVector3d::Zero();
  int matched = 0;
  for (int v = 0; v < n; ++v)
    if (map[static_cast<std::size_t>(v)] >= 0) {
      cp += P.row(v);
      cq += Q.row(map[static_cast<std::size_t>(v)]);
      ++matched;
    }
  if (matched < 3) return nullptr;
  cp /= matched;
  cq /= matched;
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  for (int v = 0; v < n; ++v)
    if (map[static_cast<std::size_t>(v)] >= 0)
      cross += (P.row(v) - cp).transpose() * (Q.row(map[static_cast<std::size_t>(v)]) - cq);
  prep->R0 = nearest_rotation(cross);
  prep->aligned = ((P.rowwise() - cp) * prep->R0.transpose()).rowwise() + cq;
  prep->nb = arap_neighbourhoods(source);
  prep->source_faces = vertex_faces(source);
  prep->target_normals = vertex_normals(target, vertex_faces(target), Q);
  prep->target_edge = build_edge_graph(target).mean_edge_length();
  prep->tree = std::make_unique<TargetTree>(3, std::cref(prep->Q), 16);
  return prep;
}

// The images the rigid alignment is fitted to (NonrigidIcpOptions::fill_start): the map's, and for
// each unmatched vertex its nearest matched vertex's along the source's edges (`from`: that vertex; -1
// where the map has it). place_filled then turns a filled-in vertex's image into its first pull.
// Without the fill, or with nothing matched, the map itself.
struct Start {
  std::vector<int> images, from;
  std::vector<double> reach;  // per vertex with a `from`: its distance from it along the source's edges
  Points shift;               // per vertex with a `from`: its displacement at the map start (place_filled)
};

Start start_of(const Mesh& source, const std::vector<int>& map, bool fill) {
  Start start{map, std::vector<int>(map.size(), -1), {}, Points()};
  if (!fill || std::find(map.begin(), map.end(), -1) == map.end()) return start;
  std::vector<int> matched, nearest;
  for (int v = 0; v < source.num_vertices(); ++v)
    if (map[static_cast<std::size_t>(v)] >= 0) matched.push_back(v);
  if (matched.empty()) return start;
  const EdgeGraph graph = build_edge_graph(source);
  const std::vector<double> distance = dijkstra_from_set(graph, matched, &nearest);
  const double edge = graph.mean_edge_length();
  start.reach.assign(map.size(), 0.0);
  for (std::size_t v = 0; v < map.size(); ++v)
    if (map[v] < 0 && nearest[v] >= 0) {
      start.reach[v] = edge > 0 ? distance[v] / edge : 0.0;
      start.from[v] = nearest[v];
      start.images[v] = map[static_cast<std::size_t>(nearest[v])];
    }
  return start;
}

// Where each filled-in vertex starts, once the rigid alignment is known: at the map start its rigid
// place shifted as far as the matched vertex it took its image from (`shift`), and in the first
// iteration of both starts pulled to the target vertex nearest that shifted place, not to the copied
// image. Pulled to the copied image, a large unmatched part is crushed onto its rim in the first step:
// on the procedural figure with half or two thirds unmatched in one piece it then ended 3.4 / 3.3
// edges off against 0.43 / 0.10 (NOTES.md section 71). The copied images still fit the alignment.
void place_filled(const Prepared& prep, const std::vector<int>& map, double copied_edges, Start* start) {
  const int n = static_cast<int>(map.size());
  start->shift = Points::Zero(n, 3);
  for (int v = 0; v < n; ++v) {
    const std::size_t i = static_cast<std::size_t>(v);
    if (map[i] >= 0 || start->from[i] < 0) continue;
    start->shift.row(v) = prep.Q.row(start->images[i]) - prep.aligned.row(start->from[i]);
    if (start->reach[i] <= copied_edges) continue;  // near the rim: the copied image stays the first pull
    const Eigen::RowVector3d place = prep.aligned.row(v) + start->shift.row(v);
    Eigen::Index nearest = 0;
    double squared = 0;
    prep.tree->index->knnSearch(place.data(), 1, &nearest, &squared);
    start->images[i] = static_cast<int>(nearest);
  }
}

// One run of the deformation, from the rigid alignment or (at_map) from the map's images, one
// iteration per step(), so that several runs can go in lockstep and be compared on the way
// (NonrigidIcpOptions::stop_margin).
class Deformation {
 public:
  // `start`: the images the run starts from (the map with its unmatched vertices filled in, Start);
  // `map` stays the one whose unmatched vertices the result keeps unmatched.
  Deformation(const Prepared& prep, const Mesh& source, const std::vector<int>& map, const Start& start,
              const NonrigidIcpOptions& options, bool at_map)
      : prep_(prep), source_(source), map_(map), options_(options), n_(source.num_vertices()), X_(prep.aligned),
        R_(static_cast<std::size_t>(n_), prep.R0), nb_(prep.nb), base_weights_(nb_.weights),
        base_mean_degree_(nb_.degree.mean()), image_(start.images), last_nearest_(static_cast<std::size_t>(n_), -1),
        two_sided_(options.reverse_weight > 0), target_n_(static_cast<int>(prep.Q.rows())),
        reverse_sum_(Points::Zero(two_sided_ ? n_ : 0, 3)), reverse_count_(two_sided_ ? static_cast<std::size_t>(n_) : 0, 0),
        chosen_(two_sided_ ? static_cast<std::size_t>(target_n_) : 0, -1), b_(n_, 3) {
    // Started at the map: matched vertices at their images, every rotation fitted to that (SVD). A
    // filled-in vertex moves as the matched vertex it took its image from: its rigid place shifted as
    // far as that one's (the unmatched part keeps its shape; at the copied image itself it would be
    // crushed onto the part's rim).
    if (at_map) {
      for (int v = 0; v < n_; ++v) {
        const std::size_t i = static_cast<std::size_t>(v);
        if (map[i] >= 0) {
          X_.row(v) = prep.Q.row(map[i]);
        } else if (start.images[i] >= 0) {
          X_.row(v) = prep.aligned.row(v) + start.shift.row(v);
        }
      }
      for_each_vertex(n_, [&](int v) { R_[static_cast<std::size_t>(v)] = nearest_rotation(edge_covariance(v)); });
    }
    levels_ = std::max(1, options.levels);
    first_weight_ = options.initial_data_weight > 0 ? options.initial_data_weight : options.data_weight;
    max_distance_ = options.max_distance_edges * prep.target_edge;
    map_reach_ = options.map_reach_edges * prep.target_edge;
    reverse_reach_ = options.reverse_reach_edges * prep.target_edge;
  }

  int iterations_done() const { return iteration_; }
  bool failed() const { return failed_; }

  // One iteration: the global step, the local step, the correspondences (and the target's side).
  // False if the global step's matrix could not be factored (the run then stops where it is).
  bool step() {
    if (failed_) return false;
    const int iteration = iteration_;
    const Points& P = prep_.P;
    const Points& Q = prep_.Q;
    const int level = iteration * levels_ / options_.iterations;
    if (iteration == 0 || level != (iteration - 1) * levels_ / options_.iterations) {
      const double t = levels_ == 1 ? 1.0 : static_cast<double>(level) / (levels_ - 1);
      if (!factor(first_weight_ * std::pow(options_.data_weight / first_weight_, t))) return fail();
    }
    // Robust weights (options.robust_strain > 0): every 20 iterations each edge's weight falls with its
    // strain, |(X_v - X_u) - R_v (P_v - P_u)| / |P_v - P_u|, as 1 / (1 + (strain / sigma)^2).
    if (options_.robust_strain > 0 && iteration > 0 && iteration % 20 == 0) {
      for (int v = 0; v < n_; ++v) {
        double degree = 0;
        for (int k = nb_.offsets[static_cast<std::size_t>(v)]; k < nb_.offsets[static_cast<std::size_t>(v) + 1]; ++k) {
          const int u = nb_.neighbors[static_cast<std::size_t>(k)];
          const Eigen::Vector3d e = (P.row(v) - P.row(u)).transpose();
          const double sv = ((X_.row(v) - X_.row(u)).transpose() - R_[static_cast<std::size_t>(v)] * e).norm();
          const double su = ((X_.row(v) - X_.row(u)).transpose() - R_[static_cast<std::size_t>(u)] * e).norm();
          const double strain = std::max(sv, su) / std::max(e.norm(), 1e-12) / options_.robust_strain;
          nb_.weights[static_cast<std::size_t>(k)] = base_weights_[static_cast<std::size_t>(k)] / (1 + strain * strain);
          degree += nb_.weights[static_cast<std::size_t>(k)];
        }
        nb_.degree[v] = degree;
      }
      const double keep = lambda_;
      if (!factor(keep / base_mean_degree_)) return fail();
      lambda_ = keep;
    }
    // Global step: the positions that best fit the rotated source edges and the images.
    for_each_vertex(n_, [&](int v) {
      Eigen::RowVector3d row = Eigen::RowVector3d::Zero();
      for (int k = nb_.offsets[static_cast<std::size_t>(v)]; k < nb_.offsets[static_cast<std::size_t>(v) + 1]; ++k) {
        const int u = nb_.neighbors[static_cast<std::size_t>(k)];
        row += (0.5 * nb_.weights[static_cast<std::size_t>(k)] *
                ((R_[static_cast<std::size_t>(v)] + R_[static_cast<std::size_t>(u)]) * (P.row(v) - P.row(u)).transpose()))
                   .transpose();
      }
      const int t = image_[static_cast<std::size_t>(v)];
      Eigen::RowVector3d pull = t >= 0 ? Eigen::RowVector3d(Q.row(t)) : Eigen::RowVector3d(X_.row(v));
      if (two_sided_ && reverse_count_[static_cast<std::size_t>(v)] > 0) {
        const double own = t >= 0 ? 1.0 : 0.0;
        pull = (own * pull + options_.reverse_weight * reverse_sum_.row(v)) /
               (own + options_.reverse_weight * reverse_count_[static_cast<std::size_t>(v)]);
      }
      row += lambda_ * pull;
      b_.row(v) = row;
    });
    X_ = solver_.solve(b_);
    derive(iteration);
    ++iteration_;
    return true;
  }

  // The objective where the run stands: the ARAP energy plus the pulls, per vertex, a vertex without
  // an image costing as much as one at the reach. After a step, X, R and the images belong together
  // as they do at the end. Summed in vertex order (deterministic).
  double objective() const {
    const Points& P = prep_.P;
    const Points& Q = prep_.Q;
    double energy = 0;
    for (int v = 0; v < n_; ++v) {
      for (int k = nb_.offsets[static_cast<std::size_t>(v)]; k < nb_.offsets[static_cast<std::size_t>(v) + 1]; ++k) {
        const int u = nb_.neighbors[static_cast<std::size_t>(k)];
        energy += nb_.weights[static_cast<std::size_t>(k)] *
                  ((X_.row(v) - X_.row(u)).transpose() - R_[static_cast<std::size_t>(v)] * (P.row(v) - P.row(u)).transpose()).squaredNorm();
      }
      const int t = image_[static_cast<std::size_t>(v)];
      energy += lambda_ * (t >= 0 ? (X_.row(v) - Q.row(t)).squaredNorm() : max_distance_ * max_distance_);
    }
    return energy / n_;
  }

  // The run's result where it stands (at the end, or where it was stopped), with its objective there.
  NonrigidIcpResult result(double energy) const {
    NonrigidIcpResult result;
    result.map = map_;
    if (failed_ || iteration_ == 0) {
      result.deformed = source_.V;  // as it is: the factorisation failed
      return result;
    }
    result.energy = energy;
    result.iterations = iteration_;
    result.pulled = static_cast<int>(std::count_if(image_.begin(), image_.end(), [](int t) { return t >= 0; }));
    // The map: each matched vertex's nearest target vertex to its deformed place. The last iteration's
    // correspondence step searched it already, at these very places (X does not move after it).
    for (int v = 0; v < n_; ++v)
      if (map_[static_cast<std::size_t>(v)] >= 0) result.map[static_cast<std::size_t>(v)] = last_nearest_[static_cast<std::size_t>(v)];
    for (int v = 0; v < n_; ++v) result.moved += result.map[static_cast<std::size_t>(v)] != map_[static_cast<std::size_t>(v)];
    result.deformed = X_;
    return result;
  }

 private:
  bool fail() {
    failed_ = true;
    return false;
  }
  // What the places imply: each vertex's rotation, its image and the target's side.
  void derive(int iteration) {
    const Points& Q = prep_.Q;
    // Local step: each vertex's rotation, from its edges before and after.
    for_each_vertex(n_, [&](int v) {
      R_[static_cast<std::size_t>(v)] = rotation_towards(edge_covariance(v).transpose(), R_[static_cast<std::size_t>(v)]);
    });
    // Correspondences: the nearest target vertex that faces the same way, within reach.
    const Points normals = vertex_normals(source_, prep_.source_faces, X_);
    for_each_vertex(n_, [&](int v) {
      const int m = map_[static_cast<std::size_t>(v)];
      auto acceptable = [&](Eigen::Index t, double squared) {
        return normals.row(v).dot(prep_.target_normals.row(t)) >= options_.normal_min && std::sqrt(squared) <= max_distance_ &&
               (map_reach_ <= 0 || m < 0 || (Q.row(t) - Q.row(m)).norm() <= map_reach_);
      };
      // The first acceptable of the 8 nearest; the nearest alone settles most vertices.
      const double query[3] = {X_(v, 0), X_(v, 1), X_(v, 2)};
      Eigen::Index nearest = 0;
      double squared = 0;
      int t = nearest_one(v, query, nearest, squared) && acceptable(nearest, squared)
                  ? static_cast<int>(nearest)
                  : first_acceptable_of_nearest(*prep_.tree, query, acceptable);
      if (t < 0 && options_.fallback_to_map) t = m;
      image_[static_cast<std::size_t>(v)] = t;
    });
    // The target's side: each target vertex's nearest deformed source vertex that faces the same way,
    // within reach; gathered in target order (deterministic). Its pulls act in the next global step,
    // so the last iteration has no use for them.
    if (two_sided_ && iteration + 1 < options_.iterations) {
      const TargetTree placed(3, std::cref(X_), 16);
      for_each_vertex(target_n_, [&](int w) {
        const double query[3] = {Q(w, 0), Q(w, 1), Q(w, 2)};
        auto acceptable = [&](Eigen::Index s, double squared_distance) {
          return std::sqrt(squared_distance) <= reverse_reach_ && normals.row(s).dot(prep_.target_normals.row(w)) >= options_.normal_min;
        };
        // The nearest alone first, as above; the 8 nearest only when it does not do.
        Eigen::Index nearest = 0;
        double squared = 0;
        chosen_[static_cast<std::size_t>(w)] = placed.index->knnSearch(query, 1, &nearest, &squared) == 1 && acceptable(nearest, squared)
                                                  ? static_cast<int>(nearest)
                                                  : first_acceptable_of_nearest(placed, query, acceptable);
      });
      reverse_sum_.setZero();
      std::fill(reverse_count_.begin(), reverse_count_.end(), 0);
      for (int w = 0; w < target_n_; ++w)
        if (const int s = chosen_[static_cast<std::size_t>(w)]; s >= 0) {
          reverse_sum_.row(s) += Q.row(w);
          ++reverse_count_[static_cast<std::size_t>(s)];
        }
    }
  }
  // The global step's matrix, L + lambda I, is the same in every iteration of a level: factored once
  // a level. A vertex without an image is pulled to where it is (no pull at all).
  bool factor(double weight) {
    lambda_ = weight * base_mean_degree_;
    std::vector<Eigen::Triplet<double>> entries;
    for (int v = 0; v < n_; ++v) {
      entries.emplace_back(v, v, nb_.degree[v] + lambda_);
      for (int k = nb_.offsets[static_cast<std::size_t>(v)]; k < nb_.offsets[static_cast<std::size_t>(v) + 1]; ++k)
        entries.emplace_back(v, nb_.neighbors[static_cast<std::size_t>(k)], -nb_.weights[static_cast<std::size_t>(k)]);
    }
    Eigen::SparseMatrix<double> A(n_, n_);
    A.setFromTriplets(entries.begin(), entries.end());
    solver_.compute(A);
    return solver_.info() == Eigen::Success;  // always, for lambda > 0: A is diagonally dominant
  }
  // The ARAP local step's matrix at v: its weighted edges before (rows) against after (columns).
  Eigen::Matrix3d edge_covariance(int v) const {
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (int k = nb_.offsets[static_cast<std::size_t>(v)]; k < nb_.offsets[static_cast<std::size_t>(v) + 1]; ++k) {
      const int u = nb_.neighbors[static_cast<std::size_t>(k)];
      covariance += nb_.weights[static_cast<std::size_t>(k)] * (prep_.P.row(v) - prep_.P.row(u)).transpose() * (X_.row(v) - X_.row(u));
    }
    return covariance;
  }
  // The nearest target vertex to v's place, as the k-d tree gives it, bounded by the distance to the
  // previous iteration's nearest: the places move little from one iteration to the next, so the bound
  // prunes most of the tree. The same vertex as an unbounded search (ties too: the traversal order is
  // the query's, and every node that can hold a point at the nearest distance is still visited).
  bool nearest_one(int v, const double* query, Eigen::Index& index, double& squared) {
    const TargetTree& tree = *prep_.tree;
    nanoflann::KNNResultSet<double, Eigen::Index> found(1);
    found.init(&index, &squared);
    const int last = last_nearest_[static_cast<std::size_t>(v)];
    if (last >= 0) {
      double bound = 0;
      for (int c = 0; c < 3; ++c) bound += (query[c] - prep_.Q(last, c)) * (query[c] - prep_.Q(last, c));
      squared = bound * (1 + 1e-9) + std::numeric_limits<double>::min();  // the previous nearest is inside
    }
    tree.index->findNeighbors(found, query, nanoflann::SearchParams());
    if (found.size() == 0 && (last < 0 || tree.index->knnSearch(query, 1, &index, &squared) == 0)) return false;
    last_nearest_[static_cast<std::size_t>(v)] = static_cast<int>(index);
    return true;
  }

  const Prepared& prep_;
  const Mesh& source_;
  const std::vector<int>& map_;
  const NonrigidIcpOptions& options_;
  const int n_;
  Points X_;
  std::vector<Eigen::Matrix3d> R_;
  Neighbourhoods nb_;  // the robust weights change it
  const std::vector<double> base_weights_;
  double lambda_ = 0;
  const double base_mean_degree_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
  int levels_ = 1;
  double first_weight_ = 0, max_distance_ = 0, map_reach_ = 0, reverse_reach_ = 0;
  std::vector<int> image_;
  std::vector<int> last_nearest_;
  // The two-sided term (options.reverse_weight > 0): per source vertex, the sum and count of the target
  // vertices whose nearest deformed source vertex it was in the last correspondence step.
  const bool two_sided_;
  const int target_n_;
  Points reverse_sum_;
  std::vector<int> reverse_count_;
  std::vector<int> chosen_;
  Points b_;
  int iteration_ = 0;
  bool failed_ = false;
};

}  // namespace

NonrigidIcpResult nonrigid_icp(const Mesh& source, const Mesh& target, const std::vector<int>& map,
                               const NonrigidIcpOptions& options, const std::vector<double>& bar) {
  if (static_cast<int>(map.size()) != source.num_vertices())
    throw InvalidInputError(fmt::format("non-rigid refinement: the map has {} entries for {} source vertices", map.size(),
                                        source.num_vertices()));
  for (const int t : map)
    if (t < -1 || t >= target.num_vertices())
      throw InvalidInputError(fmt::format("non-rigid refinement: target vertex {} out of range (the target has {})", t,
                                          target.num_vertices()));
  // Fewer than three matches: nothing to align to (the fill does not count).
  const bool enough = std::count_if(map.begin(), map.end(), [](int t) { return t >= 0; }) >= 3;
  Start start = start_of(source, map, options.fill_start && enough);
  const std::unique_ptr<Prepared> prep =
      options.enabled && options.iterations > 0 && enough ? prepare(source, target, start.images) : nullptr;
  if (prep) place_filled(*prep, map, options.fill_copied_edges, &start);
  if (!prep) {
    NonrigidIcpResult unchanged;
    unchanged.map = map;
    unchanged.deformed = source.V;
    return unchanged;
  }
  // The starts, in lockstep: one iteration of each live run (the two in parallel), and at every
  // checkpoint each live run's objective, which the bar (if any) may stop.
  std::vector<std::unique_ptr<Deformation>> runs;
  std::vector<bool> at_map;
  if (options.start != NonrigidStart::Map) {
    runs.push_back(std::make_unique<Deformation>(*prep, source, map, start, options, false));
    at_map.push_back(false);
  }
  if (options.start != NonrigidStart::Rigid) {
    runs.push_back(std::make_unique<Deformation>(*prep, source, map, start, options, true));
    at_map.push_back(true);
  }
  const std::size_t count = runs.size();
  std::vector<bool> live(count, true), stopped(count, false);
  std::vector<std::vector<double>> traces(count);
  std::vector<double> trace;  // the lowest objective among the live runs, per checkpoint
  const int every = std::max(1, options.checkpoint_every);
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    if (count == 2 && live[0] && live[1]) {
      tbb::parallel_invoke([&] { runs[0]->step(); }, [&] { runs[1]->step(); });
    } else {
      for (std::size_t k = 0; k < count; ++k)
        if (live[k]) runs[k]->step();
    }
    for (std::size_t k = 0; k < count; ++k)
      if (runs[k]->failed()) live[k] = false;
    if (std::none_of(live.begin(), live.end(), [](bool l) { return l; })) break;
    if ((iteration + 1) % every != 0) continue;
    const std::size_t checkpoint = trace.size();
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < count; ++k)
      if (live[k]) {
        traces[k].push_back(runs[k]->objective());
        lowest = std::min(lowest, traces[k].back());
      }
    trace.push_back(lowest);
    // The early stop (NonrigidIcpOptions::stop_margin): a run that lies that far above the bar at the
    // same iteration stops where it is.
    if (options.stop_margin > 0 && checkpoint < bar.size() && iteration + 1 >= options.stop_from && iteration + 1 < options.iterations) {
      for (std::size_t k = 0; k < count; ++k)
        if (live[k] && traces[k].back() > bar[checkpoint] * (1 + options.stop_margin)) {
          live[k] = false;
          stopped[k] = true;
        }
    }
    if (std::none_of(live.begin(), live.end(), [](bool l) { return l; })) break;
  }
  // The same objective from each start: the lowest end among the runs that went the whole way wins
  // (ties: the rigid start). Where the bar stopped every run, the candidate cannot win: the run that
  // stood lowest is returned, marked stopped.
  // Each run's objective where it ended (a stopped run's is its last checkpoint's), taken once.
  std::vector<double> end(count, std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < count; ++k)
    if (!runs[k]->failed()) end[k] = runs[k]->objective();
  auto lowest_of = [&](const std::vector<bool>& among) {
    std::size_t best = count;
    for (std::size_t k = 0; k < count; ++k)
      if (among[k] && (best == count || end[k] < end[best])) best = k;
    return best;
  };
  std::size_t winner = lowest_of(live);
  const bool all_stopped = winner == count && std::any_of(stopped.begin(), stopped.end(), [](bool s) { return s; });
  if (all_stopped) winner = lowest_of(stopped);
  if (winner == count) {  // every factorisation failed
    NonrigidIcpResult unchanged;
    unchanged.map = map;
    unchanged.deformed = source.V;
    return unchanged;
  }
  NonrigidIcpResult result = runs[winner]->result(end[winner]);
  result.started_at_map = at_map[winner] && count == 2;
  result.stopped = all_stopped;
  result.trace = std::move(trace);
  for (std::size_t k = 0; k < count; ++k)
    if (k != winner && !runs[k]->failed()) {
      result.other_energy = end[k];
      result.other_iterations = runs[k]->iterations_done();
    }
  return result;
}

namespace {

// One round of both ways (nonrigid_both_ways).
NonrigidIcpResult both_ways_once(const Mesh& source, const Mesh& target, const std::vector<int>& map,
                                 const NonrigidIcpResult& forward, const NonrigidIcpOptions& options) {
  const int n = source.num_vertices(), m = target.num_vertices();
  if (options.backward_iterations <= 0 || forward.iterations == 0 || forward.deformed.rows() != n || m == 0) return forward;
  // The forward run's inverse: each target vertex's nearest deformed source vertex, where that one is
  // matched.
  const Points X = forward.deformed;
  const TargetTree deformed_tree(3, std::cref(X), 16);
  std::vector<int> inverse(static_cast<std::size_t>(m), -1);
  for_each_vertex(m, [&](int t) {
    Eigen::Index index = -1;
    double squared = 0;
    const double query[3] = {target.V(t, 0), target.V(t, 1), target.V(t, 2)};
    if (deformed_tree.index->knnSearch(query, 1, &index, &squared) == 1 && map[static_cast<std::size_t>(index)] >= 0)
      inverse[static_cast<std::size_t>(t)] = static_cast<int>(index);
  });
  NonrigidIcpOptions backward = options;
  backward.iterations = options.backward_iterations;
  backward.start = NonrigidStart::Map;  // the forward run's basin: from the rigid start the backward run can leave it
  backward.backward_iterations = 0;
  const NonrigidIcpResult back = nonrigid_icp(target, source, inverse, backward);
  if (back.iterations == 0) return forward;
  // The place each source vertex's backward images imply, averaged with its forward place.
  const Points Y = back.deformed;
  const TargetTree back_tree(3, std::cref(Y), 16);
  const double reach = options.backward_reach_edges * build_edge_graph(source).mean_edge_length();
  const Points Q = target.V;
  const TargetTree target_tree(3, std::cref(Q), 16);
  NonrigidIcpResult result = forward;
  result.backward_iterations = back.iterations;
  result.backward_energy = back.energy;
  result.moved = 0;
  for_each_vertex(n, [&](int v) {
    if (map[static_cast<std::size_t>(v)] < 0) return;
    constexpr int kNearest = 4;
    std::array<Eigen::Index, kNearest> index{};
    std::array<double, kNearest> squared{};
    const double query[3] = {source.V(v, 0), source.V(v, 1), source.V(v, 2)};
    const auto found = back_tree.index->knnSearch(query, kNearest, index.data(), squared.data());
    if (found == 0 || std::sqrt(squared[0]) > reach) return;
    Eigen::RowVector3d implied = Eigen::RowVector3d::Zero();
    double weights = 0;
    for (std::size_t k = 0; k < found; ++k) {
      const double w = 1.0 / (std::sqrt(squared[k]) + 1e-12);
      implied += w * Q.row(index[k]);
      weights += w;
    }
    const Eigen::RowVector3d place = 0.5 * (X.row(v) + implied / weights);
    result.deformed.row(v) = place;
    Eigen::Index nearest = -1;
    double d2 = 0;
    if (target_tree.index->knnSearch(place.data(), 1, &nearest, &d2) == 1) result.map[static_cast<std::size_t>(v)] = static_cast<int>(nearest);
  });
  for (int v = 0; v < n; ++v) {
    result.backward_moved += result.map[static_cast<std::size_t>(v)] != forward.map[static_cast<std::size_t>(v)];
    result.moved += result.map[static_cast<std::size_t>(v)] != map[static_cast<std::size_t>(v)];
  }
  return result;
}

}  // namespace

NonrigidIcpResult nonrigid_both_ways(const Mesh& source, const Mesh& target, const std::vector<int>& map,
                                     const NonrigidIcpResult& forward, const NonrigidIcpOptions& options) {
  NonrigidIcpResult result = both_ways_once(source, target, map, forward, options);
  // Further rounds (NonrigidIcpOptions::backward_rounds): forward again from the last map, at the map
  // start, and both ways on that. The first round's objective, iterations and trace stay (the last
  // word between candidates compares them); the map, places and counts are the last round's.
  NonrigidIcpOptions again = options;
  again.start = NonrigidStart::Map;
  for (int round = 1; round < options.backward_rounds && result.backward_iterations > 0; ++round) {
    const std::vector<int> start = result.map;
    const NonrigidIcpResult next = both_ways_once(source, target, start, nonrigid_icp(source, target, start, again), again);
    if (next.backward_iterations == 0) break;
    result.map = next.map;
    result.deformed = next.deformed;
    result.backward_iterations += next.backward_iterations;
    result.backward_energy = next.backward_energy;
    result.backward_moved = result.moved = 0;
    for (std::size_t v = 0; v < result.map.size(); ++v) {
      result.backward_moved += result.map[v] != forward.map[v];
      result.moved += result.map[v] != map[v];
    }
  }
  return result;
}

}  // namespace reodesic
