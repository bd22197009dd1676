#include "reodesic/match/symmetry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace reodesic {

std::vector<std::array<int, 2>> symmetric_pairs(const ShapeData& shape, int M, const SymmetryOptions& options) {
  M = std::min(M, shape.num_samples());
  std::vector<int> closest(static_cast<std::size_t>(M), -1);
  for (int i = 0; i < M; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < M; ++j) {
      if (j == i) continue;
      const double d = std::abs(shape.agd[shape.sample_vertex(i)] - shape.agd[shape.sample_vertex(j)]);
      if (d < best) {
        best = d;
        closest[static_cast<std::size_t>(i)] = j;
      }
    }
  }
  std::vector<std::array<int, 2>> pairs;
  for (int i = 0; i < M; ++i) {
    const int j = closest[static_cast<std::size_t>(i)];
    if (j <= i || closest[static_cast<std::size_t>(j)] != i) continue;  // mutual, counted once
    const double ai = shape.agd[shape.sample_vertex(i)], aj = shape.agd[shape.sample_vertex(j)];
    if (std::abs(ai - aj) <= options.agd_tolerance * std::max(ai, aj))
      pairs.push_back({shape.sample_vertex(i), shape.sample_vertex(j)});
  }
  return pairs;
}

namespace {
SparseMap swap_targets(SparseMap map, const std::vector<std::array<int, 2>>& pairs) {
  for (VertexMatch& m : map)
    for (const auto& p : pairs) {
      if (m.target == p[0]) { m.target = p[1]; break; }
      if (m.target == p[1]) { m.target = p[0]; break; }
    }
  return map;
}
}  // namespace

std::vector<SparseMap> flipped_maps(const SparseMap& map, const std::vector<std::array<int, 2>>& target_pairs) {
  std::vector<SparseMap> out;
  auto add = [&](SparseMap flipped) {
    if (flipped == map) return;
    if (std::find(out.begin(), out.end(), flipped) != out.end()) return;
    out.push_back(std::move(flipped));
  };
  if (target_pairs.empty()) return out;
  add(swap_targets(map, target_pairs));  // bilateral: hands and feet
  if (target_pairs.size() > 1)
    for (const auto& p : target_pairs) add(swap_targets(map, {p}));  // one-way: only hands, only feet
  return out;
}

}  // namespace reodesic
