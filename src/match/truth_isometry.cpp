#include "reodesic/match/truth_isometry.h"

#include <cmath>
#include <string>

#include <fmt/core.h>

#include "reodesic/core/errors.h"

namespace reodesic {
namespace {

// Mean |g_S - g_T| over the ordered pairs of distinct matches (unit-area units).
double seeded_distortion(const ShapeData& S, const ShapeData& T, const SparseMap& m) {
  double sum = 0;
  long n = 0;
  for (const VertexMatch& x : m)
    for (const VertexMatch& y : m)
      if (x.source != y.source) {
        sum += std::abs(S.g(x.source, y.source) - T.g(x.target, y.target));
        ++n;
      }
  return n ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace

TruthIsometry truth_isometry(const Mesh& source, const Mesh& target, const std::vector<int>& map,
                             const std::vector<std::pair<int, int>>& truth, const TruthIsometryOptions& options) {
  if (static_cast<int>(map.size()) != source.num_vertices())
    throw InvalidInputError(fmt::format("the map has {} entries for {} source vertices", map.size(), source.num_vertices()));
  std::vector<int> true_image(static_cast<std::size_t>(source.num_vertices()), -1);
  for (auto it = truth.rbegin(); it != truth.rend(); ++it) {  // reverse: the first line wins
    if (it->first < 0 || it->first >= source.num_vertices() || it->second < 0 || it->second >= target.num_vertices())
      throw InvalidInputError(fmt::format("truth line ({}, {}) is out of range", it->first, it->second));
    true_image[static_cast<std::size_t>(it->first)] = it->second;
  }
  for (int t : map)
    if (t < -1 || t >= target.num_vertices()) throw InvalidInputError(fmt::format("map target {} is out of range", t));

  ShapeData S(source, options.shape), T(target, options.shape);
  SparseMap at_truth, at_map;
  std::vector<int> targets;
  for (int r = 0; r < S.num_samples(); ++r) {
    const int v = S.sample_vertex(r);
    const int t = true_image[static_cast<std::size_t>(v)], m = map[static_cast<std::size_t>(v)];
    if (t < 0 || m < 0) continue;
    at_truth.push_back({v, t, 0.0});
    at_map.push_back({v, m, 0.0});
    targets.push_back(t);
    targets.push_back(m);
  }
  if (at_truth.size() < 3)
    throw InvalidInputError(fmt::format("only {} of the {} samples have a true image and a mapped one", at_truth.size(),
                                        S.num_samples()));
  T.ensure_rows(targets);

  TruthIsometry r;
  r.samples = static_cast<int>(at_truth.size());
  const double edge = T.mean_edge;
  r.truth_seeded = seeded_distortion(S, T, at_truth) / edge;
  r.map_seeded = seeded_distortion(S, T, at_map) / edge;
  PolishRowCache cache(T);
  const PolishResult pt = polish_samples(S, T, at_truth, options.polish, &cache);
  const PolishResult pm = polish_samples(S, T, at_map, options.polish, &cache);
  r.truth_polished = pt.distortion / edge;
  r.map_polished = pm.distortion / edge;
  double drift = 0;
  int counted = 0;
  for (const VertexMatch& x : pt.map) {
    const int t = true_image[static_cast<std::size_t>(x.source)];
    if (t < 0) continue;
    drift += (T.mesh.V.row(x.target) - T.mesh.V.row(t)).norm();
    ++counted;
  }
  r.truth_polish_drift = counted ? drift / counted / edge : 0.0;
  return r;
}

}  // namespace reodesic
