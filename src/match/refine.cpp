#include "reodesic/match/refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <tbb/parallel_for.h>

namespace reodesic {
namespace {

void append_unique(SparseMap& into, const SparseMap& from) {
  for (const VertexMatch& m : from)
    if (std::find(into.begin(), into.end(), m) == into.end()) into.push_back(m);
}

std::vector<int> targets_of(const SparseMap& map) {
  std::vector<int> t;
  for (const VertexMatch& m : map) t.push_back(m.target);
  return t;
}

}  // namespace

int best_by_anchor_distances(const ShapeData& S, const ShapeData& T, const SparseMap& robust, int s,
                             const std::vector<int>& candidates) {
  std::vector<double> gs;
  std::vector<const double*> gt;
  for (const VertexMatch& m : robust) {
    gs.push_back(S.g(m.source, s));
    gt.push_back(T.row(m.target));
  }
  int best = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int w : candidates) {
    double cost = 0;
    for (std::size_t k = 0; k < gs.size() && cost < best_cost; ++k) {
      const double diff = gs[k] - gt[k][w];
      cost += diff * diff;
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = w;
    }
  }
  return best;
}

VertexMatch refine_match(const ShapeData& S, const ShapeData& T, const SparseMap& robust, const VertexMatch& m,
                         double radius) {
  const int w = best_by_anchor_distances(S, T, robust, m.source, geodesic_ball(T.graph, m.target, radius));
  return {m.source, w < 0 ? m.target : w, m.vote};
}

RefineResult trim_recover_refine(const ShapeData& S, ShapeData& T, const SparseResult& sparse,
                                 const RefineOptions& options) {
  RefineResult out;
  const SparseMap& triplet = sparse.triplet;
  out.robust = triplet;
  if (!options.enabled || sparse.map.empty()) {
    out.map = sparse.map;
    return out;
  }
  const double zeta = options.zeta_fraction * T.max_geodesic;

  // Trim: below-average votes go (Section 4.6.2) ...
  double mean_vote = 0;
  for (const VertexMatch& m : sparse.map) mean_vote += m.vote;
  mean_vote /= static_cast<double>(sparse.map.size());
  std::vector<int> all_targets(static_cast<std::size_t>(T.num_vertices()));
  std::iota(all_targets.begin(), all_targets.end(), 0);
  for (const VertexMatch& m : sparse.map) {
    if (m.vote >= mean_vote) {
      out.map.push_back(m);
      continue;
    }
    ++out.trimmed;
    // ... unless the target agrees with the geodesics to the triplet (Eq. 10 over the whole target).
    const int t_star = best_by_anchor_distances(S, T, triplet, m.source, all_targets);
    if (t_star >= 0 && T.g(m.target, t_star) < zeta) {
      out.map.push_back(m);
      ++out.recovered;
    }
  }

  // Refine: move each target within its patch to the Eq. (10) optimum; repeat with a richer robust map.
  const double radius = options.patch_radius * T.sampling_radius;
  const double confident_move = options.confident_edges * T.mean_edge;
  SparseMap current_triplet = triplet;
  for (int round = 0; round < options.rounds; ++round) {
    // The triplet's own matches are refined like the others (its targets are samples, up to half a
    // sampling radius off), and later rounds use their refined positions. Not in the paper, which
    // keeps phi*_brute3 fixed; measured on SCAPE (see NOTES.md).
    if (round > 0 && options.refine_triplet)
      for (VertexMatch& t : current_triplet)
        for (const VertexMatch& m : out.map)
          if (m.source == t.source) t.target = m.target;
    SparseMap robust = current_triplet;
    if (round > 0) append_unique(robust, farthest_matches(S, out.map, options.farthest_matches));
    T.ensure_rows(targets_of(robust));
    T.ensure_rows(targets_of(out.map));  // g(t_j, w*) for the displacement test
    std::vector<VertexMatch> moved(out.map.size());
    std::vector<char> confident(out.map.size(), 0);
    tbb::parallel_for(std::size_t{0}, out.map.size(), [&](std::size_t k) {
      moved[k] = refine_match(S, T, robust, out.map[k], radius);
      confident[k] = T.g(out.map[k].target, moved[k].target) < confident_move;
    });
    out.map = moved;
    SparseMap sure;
    for (std::size_t k = 0; k < moved.size(); ++k)
      if (confident[k]) sure.push_back(moved[k]);
    append_unique(robust, sure);
    out.robust = robust;
    out.confident = static_cast<int>(sure.size());
  }
  T.ensure_rows(targets_of(out.robust));
  T.ensure_rows(targets_of(out.map));
  return out;
}

}  // namespace reodesic
