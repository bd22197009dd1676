#pragma once
// Shapes for the matcher's tests, made in code: an icosphere with five spikes of different lengths, so
// that its extremities are distinct and it has no intrinsic symmetry (the brute force has one answer).
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "reodesic/core/mesh.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic::test {

inline Mesh spiky_sphere(int subdivisions = 4) {
  Mesh m = icosphere(subdivisions);
  const Eigen::Vector3d dirs[5] = {{0, 0, 1}, {1, 0, 0.2}, {-0.3, 1, -0.1}, {-0.6, -0.7, 0.3}, {0.2, -0.3, -1}};
  const double heights[5] = {1.6, 1.2, 0.9, 0.7, 0.5};
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.V.row(v).transpose().normalized();
    double r = 1.0;
    for (int k = 0; k < 5; ++k) {
      const double c = p.dot(dirs[k].normalized());
      r += heights[k] * std::exp(-(1.0 - c) / 0.06);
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

}  // namespace reodesic::test
