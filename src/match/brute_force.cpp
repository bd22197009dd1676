#include "reodesic/match/brute_force.h"

#include <algorithm>
#include <numeric>

#include <tbb/parallel_for.h>

#include "reodesic/core/errors.h"

namespace reodesic {

std::vector<ScoredMap> brute_force_maps(const ShapeData& S, const ShapeData& T, const BruteForceOptions& options) {
  const int M = options.num_extremities;
  if (M < 3 || M > 9) throw InvalidInputError("M (number of extremities) must be between 3 and 9, got " + std::to_string(M));
  if (M > S.num_samples() || M > T.num_samples())
    throw InvalidInputError("M (" + std::to_string(M) + ") exceeds the number of samples");

  // Each candidate as (source row, target row) pairs in source row order.
  using RowMap = std::vector<std::pair<int, int>>;
  std::vector<RowMap> candidates;
  const int wide = std::min({M + std::max(0, options.spare_extremities), S.num_samples(), T.num_samples()});
  // Injective sequences of length M from {0, .., n - 1}, in lexicographic order.
  auto injections = [M](int n, auto&& visit) {
    std::vector<int> seq;
    std::vector<char> used(static_cast<std::size_t>(n), 0);
    auto rec = [&](auto&& self) -> void {
      if (static_cast<int>(seq.size()) == M) {
        visit(seq);
        return;
      }
      for (int i = 0; i < n; ++i) {
        if (used[static_cast<std::size_t>(i)]) continue;
        used[static_cast<std::size_t>(i)] = 1;
        seq.push_back(i);
        self(self);
        seq.pop_back();
        used[static_cast<std::size_t>(i)] = 0;
      }
    };
    rec(rec);
  };
  // The M source extremities into the first `wide` target samples (M! of them when wide = M) ...
  injections(options.widen_target ? wide : M, [&](const std::vector<int>& t) {
    RowMap m;
    for (int r = 0; r < M; ++r) m.push_back({r, t[static_cast<std::size_t>(r)]});
    candidates.push_back(std::move(m));
  });
  // ... and M of the first `wide` source samples onto the M target extremities (the bijections among
  // the first M are already there).
  if (wide > M && options.widen_source)
    injections(wide, [&](const std::vector<int>& s) {
      if (*std::max_element(s.begin(), s.end()) < M) return;
      RowMap m;
      for (int r = 0; r < M; ++r) m.push_back({s[static_cast<std::size_t>(r)], r});
      std::sort(m.begin(), m.end());
      candidates.push_back(std::move(m));
    });

  std::vector<ScoredMap> scored(candidates.size());
  tbb::parallel_for(std::size_t{0}, candidates.size(), [&](std::size_t p) {
    SparseMap map;
    for (const auto& [rs, rt] : candidates[p]) map.push_back({S.sample_vertex(rs), T.sample_vertex(rt), 0.0});
    // Section 4.3: during the brute force the robust map is the permutation's first three matches.
    const SparseMap robust(map.begin(), map.begin() + 3);
    scored[p] = {map, isometric_distortion(S, T, map, robust, options.distance).total};
  });
  std::stable_sort(scored.begin(), scored.end(),
                   [](const ScoredMap& a, const ScoredMap& b) { return a.distortion < b.distortion; });
  if (static_cast<int>(scored.size()) > options.keep) scored.resize(static_cast<std::size_t>(std::max(1, options.keep)));
  return scored;
}

}  // namespace reodesic
