#include "reodesic/match/selection.h"

#include <algorithm>
#include <numeric>

#include "reodesic/core/errors.h"

namespace reodesic {
namespace {

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

}  // namespace

CandidateRanking rank_candidates(const std::vector<RankedCandidate>& candidates,
                        const std::function<double(std::size_t, std::size_t)>& apart, double weight,
                        double class_radii, double orientation_weight) {
  if (candidates.empty()) throw Error("internal: rank_candidates needs a candidate");
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return candidates[a].distortion < candidates[b].distortion;
  });
  CandidateRanking r;
  r.class_of.assign(candidates.size(), -1);
  std::vector<std::vector<double>> rigidities;  // per class: its members'
  for (const std::size_t i : order) {
    int joined = -1;
    if (class_radii > 0)
      for (std::size_t c = 0; c < r.founder.size() && joined < 0; ++c)
        if (apart(r.founder[c], i) <= class_radii) joined = static_cast<int>(c);
    if (joined < 0) {
      joined = static_cast<int>(r.founder.size());
      r.founder.push_back(i);
      rigidities.emplace_back();
    }
    r.class_of[i] = joined;
    rigidities[static_cast<std::size_t>(joined)].push_back(candidates[i].rigidity);
  }
  for (std::size_t c = 0; c < r.founder.size(); ++c)
    r.key.push_back(candidates[r.founder[c]].distortion + weight * median(rigidities[c]));
  // The classes by key; classes are founded in the order of distortion, and a tie in key goes to the
  // founder that came first. The first is the winner's class, the second the runner-up's.
  std::vector<std::size_t> by_key(r.founder.size());
  std::iota(by_key.begin(), by_key.end(), std::size_t{0});
  std::stable_sort(by_key.begin(), by_key.end(), [&](std::size_t a, std::size_t b) {
    return r.key[a] < r.key[b] || (r.key[a] == r.key[b] && r.founder[a] < r.founder[b]);
  });
  const std::size_t best = by_key[0];
  // Within a class: distortion plus the orientation term, ties to the earlier candidate.
  auto score = [&](std::size_t i) { return candidates[i].distortion + orientation_weight * (1 - candidates[i].orientation); };
  auto elect = [&](std::size_t c) {
    std::size_t w = r.founder[c];
    for (std::size_t i = 0; i < candidates.size(); ++i)
      if (r.class_of[i] == static_cast<int>(c) && (score(i) < score(w) || (score(i) == score(w) && i < w))) w = i;
    return w;
  };
  r.winner = elect(best);
  if (by_key.size() > 1) {
    r.runner_up = elect(by_key[1]);
    r.runner_up_gap = r.key[by_key[1]] - r.key[best];
  }
  return r;
}

}  // namespace reodesic
