// Extrinsic reflective symmetry by ICP on the plane (for evaluation up to the left-right flip).
#include "reodesic/eval/reflection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>

#include "reodesic/check/mesh_info.h"
#include "reodesic/core/errors.h"

namespace reodesic {

namespace {

// nanoflann's dataset interface over the referenced vertices.
struct Cloud {
  std::vector<Eigen::Vector3d> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][static_cast<Eigen::Index>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::size_t>;

Eigen::Vector3d reflect(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector3d& c) {
  return p - 2.0 * (p - c).dot(n) * n;
}

std::size_t nearest(const Tree& tree, const Eigen::Vector3d& q, double* squared = nullptr) {
  std::size_t index = 0;
  double d2 = 0;
  nanoflann::KNNResultSet<double, std::size_t> result(1);
  result.init(&index, &d2);
  tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  if (squared) *squared = d2;
  return index;
}

}  // namespace

Reflection reflective_symmetry(const Mesh& mesh, const ReflectionOptions& options) {
  std::vector<char> used(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(mesh.F(f, k))] = 1;
  Cloud cloud;
  std::vector<int> vertex_of;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (used[static_cast<std::size_t>(v)]) {
      cloud.points.emplace_back(mesh.V.row(v).transpose());
      vertex_of.push_back(v);
    }
  const std::size_t n = cloud.points.size();
  if (n < 4) throw InvalidInputError("reflective_symmetry: " + std::to_string(n) + " vertices in faces, fewer than 4");
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();

  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) centroid += p;
  centroid /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : cloud.points) cov += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
  const double edge = mesh_info(mesh).mean_edge_length;

  Reflection best;
  best.residual = std::numeric_limits<double>::infinity();
  std::vector<double> d2(n);
  std::vector<std::size_t> partner(n), order(n);
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d normal = pca.eigenvectors().col(axis).normalized(), point = centroid;
    for (int it = 0; it < options.iterations; ++it) {
      for (std::size_t i = 0; i < n; ++i) partner[i] = nearest(tree, reflect(cloud.points[i], normal, point), &d2[i]);
      // The closest pairs fit the plane: midpoints lie on it, differences run along its normal.
      std::iota(order.begin(), order.end(), std::size_t{0});
      const std::size_t keep = std::max<std::size_t>(3, static_cast<std::size_t>(options.keep * static_cast<double>(n)));
      std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(keep - 1), order.end(),
                       [&](std::size_t a, std::size_t b) { return d2[a] < d2[b] || (d2[a] == d2[b] && a < b); });
      Eigen::Matrix3d along = Eigen::Matrix3d::Zero();
      Eigen::Vector3d mid = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < keep; ++k) {
        const std::size_t i = order[k];
        const Eigen::Vector3d d = cloud.points[i] - cloud.points[partner[i]];
        along += d * d.transpose();
        mid += 0.5 * (cloud.points[i] + cloud.points[partner[i]]);
      }
      mid /= static_cast<double>(keep);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> fit(along);
      Eigen::Vector3d next = fit.eigenvectors().col(2).normalized();
      if (next.dot(normal) < 0) next = -next;
      // Pairs across the plane all but vanish when the plane is degenerate; keep the old normal then.
      if (!(fit.eigenvalues()[2] > 0) || !next.allFinite()) next = normal;
      const bool settled = (next - normal).norm() < 1e-9 && (mid - point).norm() < 1e-9 * std::max(1.0, edge);
      normal = next;
      point = mid;
      if (settled) break;
    }
    double sum = 0;
    std::size_t far = 0, fixed = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double e2 = 0;
      fixed += nearest(tree, reflect(cloud.points[i], normal, point), &e2) == i;
      sum += std::sqrt(e2);
      far += std::sqrt(e2) > 3.0 * edge;
    }
    // The plane of a flat mesh reflects every vertex onto itself: a symmetry, but no use.
    if (2 * fixed > n) continue;
    const double residual = sum / static_cast<double>(n) / std::max(edge, 1e-300);
    if (residual < best.residual) {
      best.residual = residual;
      best.far_share = static_cast<double>(far) / static_cast<double>(n);
      best.normal = normal;
      best.point = point;
    }
  }
  if (!std::isfinite(best.residual))
    throw InvalidInputError("reflective_symmetry: every plane found fixes most vertices (a flat mesh's own plane)");
  best.map.assign(static_cast<std::size_t>(mesh.num_vertices()), -1);
  for (std::size_t i = 0; i < n; ++i)
    best.map[static_cast<std::size_t>(vertex_of[i])] = vertex_of[nearest(tree, reflect(cloud.points[i], best.normal, best.point))];
  return best;
}

std::vector<std::pair<int, int>> mirrored_truth(const std::vector<std::pair<int, int>>& truth,
                                                const std::vector<int>& symmetry) {
  std::vector<std::pair<int, int>> out;
  out.reserve(truth.size());
  for (const auto& [i, j] : truth) {
    if (j < 0 || j >= static_cast<int>(symmetry.size()))
      throw InvalidInputError("symmetry: target vertex " + std::to_string(j) + " of the truth is beyond the symmetry's " +
                              std::to_string(symmetry.size()) + " vertices");
    if (symmetry[static_cast<std::size_t>(j)] >= 0) out.emplace_back(i, symmetry[static_cast<std::size_t>(j)]);
  }
  return out;
}

}  // namespace reodesic
