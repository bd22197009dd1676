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

  std::vector<std::vector<int>> permutations;
  std::vector<int> perm(static_cast<std::size_t>(M));
  std::iota(perm.begin(), perm.end(), 0);
  do permutations.push_back(perm);
  while (std::next_permutation(perm.begin(), perm.end()));

  std::vector<ScoredMap> scored(permutations.size());
  tbb::parallel_for(std::size_t{0}, permutations.size(), [&](std::size_t p) {
    SparseMap map;
    for (int r = 0; r < M; ++r)
      map.push_back({S.sample_vertex(r), T.sample_vertex(permutations[p][static_cast<std::size_t>(r)]), 0.0});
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
