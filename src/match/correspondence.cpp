#include "reodesic/match/correspondence.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
