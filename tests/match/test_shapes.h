#pragma once
// Shapes for the matcher's tests, made in code: an icosphere with five spikes of different lengths, so
// that its extremities are distinct and it has no intrinsic symmetry (the brute force has one answer).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "reodesic/core/mesh.h"
#include "reodesic/match/correspondence.h"
#include "reodesic/match/shape_data.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic::test {

// `ellipticity` > 0 makes each spike a horn whose cross-section is an ellipse (stretched by that
// fraction) turning about the horn's axis along its length, one radian per width: no plane maps such
// a horn onto itself (a helix is chiral, like a hand with its thumb).
inline Mesh spiky_sphere(int subdivisions = 4, double ellipticity = 0.0) {
  Mesh m = icosphere(subdivisions);
  const Eigen::Vector3d dirs[5] = {{0, 0, 1}, {1, 0, 0.2}, {-0.3, 1, -0.1}, {-0.6, -0.7, 0.3}, {0.2, -0.3, -1}};
  const double heights[5] = {1.6, 1.2, 0.9, 0.7, 0.5};
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.V.row(v).transpose().normalized();
    double r = 1.0;
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d d = dirs[k].normalized();
      const double c = p.dot(d);
      double width = 0.06;  // in 1 - cos of the angle to the spike's axis
      if (ellipticity > 0) {
        const Eigen::Vector3d u = d.unitOrthogonal(), w = d.cross(u);
        width *= 1 + ellipticity * std::cos(2 * (std::atan2(p.dot(w), p.dot(u)) - (1 - c) / 0.06));
      }
      r += heights[k] * std::exp(-(1.0 - c) / width);
    }
    m.V.row(v) = (r * p).transpose();
  }
  return m;
}

inline Mesh rigidly_moved(const Mesh& m, double scale = 1.0) {
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) * Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  Mesh out = m;
  for (int v = 0; v < m.num_vertices(); ++v)
    out.V.row(v) = (scale * (R * m.V.row(v).transpose()) + Eigen::Vector3d(3, -1, 2)).transpose();
  return out;
}

// A copy stretched by `factor` along x: not isometric, and every HKS changes (the HKS priors' tests).
inline Mesh stretched_along_x(const Mesh& m, double factor = 1.2) {
  Mesh out = m;
  out.V.col(0) *= factor;
  return out;
}

// Vertex i of the result is vertex perm[i] of m.
inline Mesh permuted(const Mesh& m, const std::vector<int>& perm) {
  std::vector<int> inverse(perm.size());
  for (std::size_t i = 0; i < perm.size(); ++i) inverse[static_cast<std::size_t>(perm[i])] = static_cast<int>(i);
  Mesh out;
  out.V.resize(m.V.rows(), 3);
  for (std::size_t i = 0; i < perm.size(); ++i) out.V.row(static_cast<Eigen::Index>(i)) = m.V.row(perm[i]);
  out.F = m.F;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) out.F(f, c) = inverse[static_cast<std::size_t>(m.F(f, c))];
  return out;
}

inline std::vector<int> random_permutation(int n, unsigned seed) {
  std::vector<int> p(static_cast<std::size_t>(n));
  std::iota(p.begin(), p.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

// A texture-seam-like cut: the vertices where faces above z = 0 meet faces below it, on the x > 0 half,
// get copies at the end (same positions), and the faces above use the copies. Vertex i < #V of the
// result is vertex i of m.
inline Mesh with_seam(const Mesh& m) {
  const int n = m.num_vertices();
  std::vector<char> above(static_cast<std::size_t>(m.num_faces())), lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
  for (int f = 0; f < m.num_faces(); ++f) {
    const double z = (m.V(m.F(f, 0), 2) + m.V(m.F(f, 1), 2) + m.V(m.F(f, 2), 2)) / 3;
    above[static_cast<std::size_t>(f)] = z >= 0;
    for (int k = 0; k < 3; ++k) (z >= 0 ? hi : lo)[static_cast<std::size_t>(m.F(f, k))] = 1;
  }
  std::vector<int> copy(static_cast<std::size_t>(n), -1);
  int next = n;
  for (int v = 0; v < n; ++v)
    if (lo[static_cast<std::size_t>(v)] && hi[static_cast<std::size_t>(v)] && m.V(v, 0) > 0) copy[static_cast<std::size_t>(v)] = next++;
  Mesh out;
  out.V.resize(next, 3);
  out.V.topRows(n) = m.V;
  for (int v = 0; v < n; ++v)
    if (copy[static_cast<std::size_t>(v)] >= 0) out.V.row(copy[static_cast<std::size_t>(v)]) = m.V.row(v);
  out.F = m.F;
  for (int f = 0; f < m.num_faces(); ++f)
    if (above[static_cast<std::size_t>(f)])
      for (int k = 0; k < 3; ++k)
        if (const int c = copy[static_cast<std::size_t>(out.F(f, k))]; c >= 0) out.F(f, k) = c;
  return out;
}

// The demo's figure in its bent pose and the same figure with its hand-to-hip tunnel. The tunnel keeps
// every vertex of the bent figure where it was, so the truth is the identity on the bent figure's
// vertices that the tunnelled one still uses (`original`).
struct TunnelledFigure {
  Mesh bent, tunnel;
  std::vector<int> used;  // the bent figure's referenced vertices, ascending
  bool original(int v) const { return v < bent.num_vertices() && std::binary_search(used.begin(), used.end(), v); }
  // The truth at the samples of S (the tunnelled figure) that are original vertices.
  SparseMap truth_at_samples(const ShapeData& S) const {
    SparseMap truth;
    for (int r = 0; r < S.num_samples(); ++r)
      if (original(S.sample_vertex(r))) truth.push_back({S.sample_vertex(r), S.sample_vertex(r), 0.0});
    return truth;
  }
};
inline TunnelledFigure tunnelled_figure() {
  FigureOptions options;
  options.pose = 1.0;
  TunnelledFigure f;
  f.bent = articulated_figure(options);
  options.tunnel = true;
  f.tunnel = articulated_figure(options);
  f.used = referenced_vertices(f.bent);
  return f;
}

// `mesh` with a stray triangle hung on the edge from corner 0 to corner 1 of face `f`, its third
// corner a new vertex (the last) at `tip`: a non-manifold edge where that edge had two faces.
inline Mesh with_fin(const Mesh& mesh, Eigen::Index f, const Eigen::RowVector3d& tip) {
  Mesh out = mesh;
  const int a = mesh.F(f, 0), b = mesh.F(f, 1), n = mesh.num_vertices();
  out.V.conservativeResize(n + 1, 3);
  out.V.row(n) = tip;
  out.F.conservativeResize(mesh.num_faces() + 1, 3);
  out.F.row(mesh.num_faces()) << b, a, n;
  return out;
}

// The midpoint of the edge from corner 0 to corner 1 of face `f`.
inline Eigen::RowVector3d edge_midpoint(const Mesh& mesh, Eigen::Index f) {
  return 0.5 * (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)));
}

}  // namespace reodesic::test
