#include "reodesic/match/chirality.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace reodesic {
namespace {

// The vertices of the two-ring of v (v excluded, repeats allowed: they only reweigh the fit).
void two_ring(const EdgeGraph& g, int v, std::vector<int>& out) {
  out.clear();
  for (int e = g.offsets[static_cast<std::size_t>(v)]; e < g.offsets[static_cast<std::size_t>(v) + 1]; ++e) {
    const int a = g.neighbors[static_cast<std::size_t>(e)];
    out.push_back(a);
    for (int f = g.offsets[static_cast<std::size_t>(a)]; f < g.offsets[static_cast<std::size_t>(a) + 1]; ++f) {
      const int b = g.neighbors[static_cast<std::size_t>(f)];
      if (b != v) out.push_back(b);
    }
  }
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

std::vector<double> chirality_signature(const ShapeData& shape, std::span<const double* const> fields, int v,
                                        double min_gradient) {
  const int K = static_cast<int>(fields.size());
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(K * (K - 1) * (K - 2) / 6));
  // Unit directions towards each anchor in a tangent basis (b1, b2) with b1 x b2 = n; valid[k] = 0
  // where the gradient is too short to mean a direction.
  std::vector<Eigen::Vector2d> u(static_cast<std::size_t>(K), Eigen::Vector2d::Zero());
  std::vector<char> valid(static_cast<std::size_t>(K), 0);
  const Eigen::Vector3d n = shape.normals.row(v).transpose();
  std::vector<int> ring;
  two_ring(shape.graph, v, ring);
  if (n.squaredNorm() > 0.5 && ring.size() >= 3) {
    const Eigen::Vector3d any = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d b1 = n.cross(any).normalized(), b2 = n.cross(b1);
    const Eigen::Vector3d x = shape.mesh.V.row(v).transpose();
    Eigen::Matrix2d AtA = Eigen::Matrix2d::Zero();
    for (int w : ring) {
      const Eigen::Vector3d e = shape.mesh.V.row(w).transpose() - x;
      const Eigen::Vector2d p(e.dot(b1), e.dot(b2));
      AtA += p * p.transpose();
    }
    if (std::abs(AtA.determinant()) > 1e-30) {
      const Eigen::Matrix2d inv = AtA.inverse();
      for (int k = 0; k < K; ++k) {
        const double* d = fields[static_cast<std::size_t>(k)];
        if (!std::isfinite(d[v])) continue;
        Eigen::Vector2d Atb = Eigen::Vector2d::Zero();
        bool finite = true;
        for (int w : ring) {
          const Eigen::Vector3d e = shape.mesh.V.row(w).transpose() - x;
          finite &= std::isfinite(d[w]);
          Atb += Eigen::Vector2d(e.dot(b1), e.dot(b2)) * (d[w] - d[v]);
        }
        const Eigen::Vector2d grad = inv * Atb;
        if (!finite || !(grad.norm() >= min_gradient)) continue;
        u[static_cast<std::size_t>(k)] = -grad.normalized();
        valid[static_cast<std::size_t>(k)] = 1;
      }
    }
  }
  constexpr double kLargest = 1.5 * 1.7320508075688772;  // 3 sqrt(3) / 2
  for (int i = 0; i < K; ++i)
    for (int j = i + 1; j < K; ++j)
      for (int k = j + 1; k < K; ++k) {
        const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j), c = static_cast<std::size_t>(k);
        if (!valid[a] || !valid[b] || !valid[c]) {
          out.push_back(0.0);
          continue;
        }
        out.push_back((cross2(u[a], u[b]) + cross2(u[b], u[c]) + cross2(u[c], u[a])) / kLargest);
      }
  return out;
}

ChiralityAgreement chirality_agreement(std::span<const double> a, std::span<const double> b) {
  ChiralityAgreement r;
  double dot = 0;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t k = 0; k < n; ++k) {
    dot += a[k] * b[k];
    r.weight += std::abs(a[k] * b[k]);
  }
  r.agreement = r.weight > 0 ? dot / r.weight : 0.0;
  return r;
}


SparseMap chirality_seeds(const ShapeData& S, ShapeData& T, const SparseMap& triplet, double min_magnitude) {
  std::vector<int> targets;
  for (const VertexMatch& m : triplet) targets.push_back(m.target);
  T.ensure_rows(targets);
  const std::vector<const double*> fs{S.row(triplet[0].source), S.row(triplet[1].source), S.row(triplet[2].source)};
  const std::vector<const double*> ft{T.row(triplet[0].target), T.row(triplet[1].target), T.row(triplet[2].target)};
  const int VT = T.num_vertices();
  std::vector<double> side_t(static_cast<std::size_t>(VT), 0.0);
  tbb::parallel_for(tbb::blocked_range<int>(0, VT, 512), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v < r.end(); ++v) side_t[static_cast<std::size_t>(v)] = chirality_signature(T, ft, v)[0];
  });
  SparseMap seeds = triplet;
  std::vector<VertexMatch> found(static_cast<std::size_t>(S.num_samples()), VertexMatch{-1, -1, 0});
  tbb::parallel_for(0, S.num_samples(), [&](int row) {
    const int s = S.sample_vertex(row);
    for (const VertexMatch& m : triplet)
      if (m.source == s) return;
    const double side = chirality_signature(S, fs, s)[0];
    if (std::abs(side) < min_magnitude) return;
    double best = std::numeric_limits<double>::infinity();
    int arg = -1;
    for (int t = 0; t < VT; ++t) {
      const double c = side_t[static_cast<std::size_t>(t)];
      if (std::abs(c) < min_magnitude || (c > 0) != (side > 0)) continue;
      double cost = 0;
      for (int k = 0; k < 3; ++k) cost += std::abs(fs[static_cast<std::size_t>(k)][s] - ft[static_cast<std::size_t>(k)][t]);
      if (cost < best) {
        best = cost;
        arg = t;
      }
    }
    if (arg >= 0) found[static_cast<std::size_t>(row)] = {s, arg, 0};
  });
  for (const VertexMatch& m : found)
    if (m.source >= 0) seeds.push_back(m);
  std::vector<int> rows;
  for (const VertexMatch& m : seeds) rows.push_back(m.target);
  T.ensure_rows(rows);
  return seeds;
}

}  // namespace reodesic
