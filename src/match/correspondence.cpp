#include "reodesic/match/correspondence.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace reodesic {

DistancePair compared_distances(const ShapeData& S, const ShapeData& T, const SparseMap& robust,
                                int s_i, int s_l, int t_j, int t_m, DistanceKind kind) {
  if (kind == DistanceKind::Geodesic || robust.empty()) return {S.g(s_l, s_i), T.g(t_m, t_j)};
  // Eq. (3): the through-match whose two sums are closest; Eq. (4): those sums.
  DistancePair best{0, 0};
  double best_gap = std::numeric_limits<double>::infinity();
  for (const VertexMatch& m : robust) {
    const double* ga = S.row(m.source);
    const double* gb = T.row(m.target);
    const double ds = ga[s_i] + ga[s_l];
    const double dt = gb[t_j] + gb[t_m];
    const double gap = std::abs(ds - dt);
    if (gap < best_gap) {  // strict: ties keep the earlier match (deterministic)
      best_gap = gap;
      best = {ds, dt};
    }
  }
  if (!std::isfinite(best_gap)) return {S.g(s_l, s_i), T.g(t_m, t_j)};
  return best;
}

Distortion isometric_distortion(const ShapeData& S, const ShapeData& T, const SparseMap& map,
                                const SparseMap& robust, DistanceKind kind) {
  Distortion out;
  const std::size_t n = map.size();
  out.per_match.assign(n, 0.0);
  if (n < 2) {
    out.total = n == 0 ? std::numeric_limits<double>::infinity() : 0.0;
    return out;
  }
  // Eq. (8): mean squared difference of the compared distances to every other match; Eq. (7): mean.
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0;
    for (std::size_t l = 0; l < n; ++l) {
      if (l == i) continue;
      const DistancePair d =
          compared_distances(S, T, robust, map[i].source, map[l].source, map[i].target, map[l].target, kind);
      const double diff = d.source - d.target;
      sum += std::isfinite(diff) ? diff * diff : 1.0;  // unreachable pairs: a unit-area-sized penalty
    }
    out.per_match[i] = sum / static_cast<double>(n - 1);
    out.total += out.per_match[i];
  }
  out.total /= static_cast<double>(n);
  return out;
}

double orientation_agreement(const ShapeData& S, const ShapeData& T, const SparseMap& map) {
  constexpr std::size_t kNeighbours = 6;
  const std::size_t n = map.size();
  if (n < 4) return 0.5;
  // Signed sine of the corner angle at c of the triangle (c, a, b) about the normal at c.
  auto winding = [](const ShapeData& X, int c, int a, int b) {
    const Eigen::Vector3d o = X.mesh.V.row(c).transpose();
    const Eigen::Vector3d u = X.mesh.V.row(a).transpose() - o, v = X.mesh.V.row(b).transpose() - o;
    const Eigen::Vector3d nc = X.normals.row(c).transpose();
    const double scale = nc.norm() * u.norm() * v.norm();
    return scale > 0 ? nc.dot(u.cross(v)) / scale : 0.0;
  };
  double agree = 0, total = 0;
  std::vector<std::pair<double, std::size_t>> near(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double* gs = S.row(map[i].source);
    for (std::size_t k = 0; k < n; ++k) near[k] = {k == i ? std::numeric_limits<double>::infinity() : gs[map[k].source], k};
    const std::size_t K = std::min(kNeighbours, n - 1);
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(K), near.end());
    // Every corner at match i of a triangle with two of its nearest matches, weighted by how far from
    // degenerate the triangle is on both shapes.
    for (std::size_t a = 0; a < K; ++a)
      for (std::size_t b = a + 1; b < K; ++b) {
        const std::size_t p = near[a].second, q = near[b].second;
        const double ws = winding(S, map[i].source, map[p].source, map[q].source);
        const double wt = winding(T, map[i].target, map[p].target, map[q].target);
        const double w = std::min(std::abs(ws), std::abs(wt));
        total += w;
        if (ws * wt > 0) agree += w;
      }
  }
  return total > 0 ? agree / total : 0.5;
}

SparseMap farthest_matches(const ShapeData& S, const SparseMap& map, int count) {
  SparseMap sorted = map;
  std::stable_sort(sorted.begin(), sorted.end(), [&](const VertexMatch& a, const VertexMatch& b) {
    const int ra = S.sample_row(a.source), rb = S.sample_row(b.source);
    return (ra < 0 ? 1 << 30 : ra) < (rb < 0 ? 1 << 30 : rb);
  });
  if (static_cast<int>(sorted.size()) > count) sorted.resize(static_cast<std::size_t>(count));
  return sorted;
}

}  // namespace reodesic
