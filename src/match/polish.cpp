#include "reodesic/match/polish.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <deque>
#include <map>
#include <optional>
#include <queue>

#include <tbb/parallel_for.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "reodesic/core/errors.h"
#include "reodesic/core/simd.h"

namespace reodesic {

PolishRowCache::PolishRowCache(const ShapeData& T, std::size_t capacity) : T_(T), capacity_(capacity) {
  if (capacity_ == 0) {
    // About 256 MB of rows, and never fewer than a few polishing runs' worth.
    const std::size_t bytes_per_row = sizeof(float) * static_cast<std::size_t>(std::max(1, T.num_vertices()));
    capacity_ = std::max<std::size_t>(256, (std::size_t{256} << 20) / bytes_per_row);
  }
}

void PolishRowCache::require(const std::vector<int>& vertices) {
  std::vector<int> missing;
  for (int v : vertices)
    if (!rows_.count(v)) missing.push_back(v);
  std::sort(missing.begin(), missing.end());
  missing.erase(std::unique(missing.begin(), missing.end()), missing.end());
  std::vector<std::vector<float>> fresh(missing.size());
  tbb::parallel_for(std::size_t{0}, missing.size(), [&](std::size_t k) {
    // A row the target holds already (a sample's, an anchor's: an eighth of them on SCAPE 002->003)
    // is the same Dijkstra run, narrowed.
    std::vector<double> own;
    const double* d = T_.has_row(missing[k]) ? T_.row(missing[k]) : (own = dijkstra(T_.graph, missing[k])).data();
    const auto n = static_cast<std::size_t>(T_.num_vertices());
    fresh[k].resize(n);
    for (std::size_t v = 0; v < n; ++v) fresh[k][v] = std::isfinite(d[v]) ? static_cast<float>(d[v]) : kInf;
  });
  for (std::size_t k = 0; k < missing.size(); ++k) {
    rows_.emplace(missing[k], std::move(fresh[k]));
    order_.push_back(missing[k]);
  }
  computed_rows_ += missing.size();
  // Drop the oldest rows that are not wanted now until the cache fits again.
  if (rows_.size() > capacity_) {
    std::vector<int> keep(vertices);
    std::sort(keep.begin(), keep.end());
    std::deque<int> kept;
    while (!order_.empty() && rows_.size() > capacity_) {
      const int v = order_.front();
      order_.pop_front();
      if (std::binary_search(keep.begin(), keep.end(), v)) kept.push_back(v);
      else rows_.erase(v);
    }
    order_.insert(order_.begin(), kept.begin(), kept.end());
  }
}

void PolishRowCache::release() {
  rows_.clear();
  order_.clear();
}

namespace {

constexpr float kFar = 1.0f;  // an unreachable pair costs a unit-area length (like Eq. 8's penalty)

float gap(float s, float t) { return std::isfinite(t) ? std::abs(s - t) : kFar; }

// The fold guard reads the HKS of both shapes (set with their heat times).
void require_hks(const ShapeData& S, const ShapeData& T) {
  if (S.hks.size() != S.num_vertices() || T.hks.size() != T.num_vertices())
    throw Error("internal: the fold guard needs both shapes' heat times set (ShapeData::set_heat_times)");
}

// The fold guard's rule for two images in one place whose sources are far apart: the sample whose
// HKS (Section 4.8's f) disagrees clearly more with the place leaves it. Mirror partners (a left and a
// right paw) have the same HKS; no local test tells which of them is wrong, and the guard leaves them.
bool must_leave(double disagreement, double other_disagreement, const PolishOptions& o) {
  return disagreement > o.fold_hks_ratio * other_disagreement && disagreement - other_disagreement > o.fold_hks_margin;
}

// A fold the rule decides: sources at least `far` apart (g_S = gs), images within `near` (g_T = gt),
// and one of the two must leave (di, dj: their HKS disagreements with their images).
bool decided_fold(double gs, double gt, double di, double dj, double far, double near, const PolishOptions& o) {
  return gs >= far && gt < near && (must_leave(di, dj, o) || must_leave(dj, di, o));
}

// Vertices the image of one sample may not take (the fold guard): within `radius` of the image of a
// sample far from it in the source, where its HKS would disagree clearly more than that one's does.
struct Exclusion {
  struct Keeper {
    const float* row;       // distances from the keeper's image
    double disagreement;    // |f_S(keeper) - f_T(its image)|
  };
  std::vector<Keeper> keepers;
  std::vector<const float*> forced;  // images this one must keep `forced_radius` away from (Apart)
  float forced_radius = 0;
  float radius = 0;
  double f_source = 0;      // f_S of the sample being placed
  const Eigen::VectorXd* f_target = nullptr;
  const PolishOptions* options = nullptr;
  bool excludes(int v) const {
    for (const float* row : forced)
      if (row[v] < forced_radius) return true;
    for (const Keeper& k : keepers)
      if (k.row[v] < radius && must_leave(std::abs(f_source - (*f_target)[v]), k.disagreement, *options)) return true;
    return false;
  }
};

// PolishOptions::hks_weight: a target vertex v costs scale |f_s - f[v]| before any distance term.
struct HksPrior {
  const float* f = nullptr;  // f_T per target vertex
  float f_s = 0;             // f_S of the sample being placed
  float scale = 0;
};

#if defined(REODESIC_AVX2_FORMS)
// best_vertex's blocks of eight vertices with AVX2 (only where the CPU has it: avx2_enabled()), from
// vertex 0 while eight fit; returns the first vertex it did not try. The same per-lane arithmetic as
// the SSE2 blocks (AVX2 alone, without FMA, so no multiply and add are fused into one rounding), the
// same stop per block and lanes taken in vertex order: the scalar loop's argmin, bit for bit. Twice
// the lanes of SSE2 for the polishing's inner loop: a SCAPE pair asks for about a billion of SSE2's
// four-lane terms (38 of a block's 49 on average: near the optimum few lanes stop early).
template <class Take>
__attribute__((target("avx2"))) int avx2_blocks(int VT, const std::vector<float>& want, const std::vector<const float*>& rows,
                                                const std::vector<float>* weight, const float* within, float radius,
                                                const HksPrior* prior, const float& best_cost, Take&& take) {
  const std::size_t K = want.size();
  const __m256 sign = _mm256_set1_ps(-0.0f), inf = _mm256_set1_ps(std::numeric_limits<float>::infinity()),
               far = _mm256_set1_ps(kFar), limit = _mm256_set1_ps(radius);
  int v = 0;
  for (; v + 8 <= VT; v += 8) {
    __m256 cost = _mm256_setzero_ps();
    if (prior)
      cost = _mm256_mul_ps(_mm256_set1_ps(prior->scale),
                           _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_set1_ps(prior->f_s), _mm256_loadu_ps(prior->f + v))));
    if (within) {
      const __m256 inside = _mm256_cmp_ps(_mm256_loadu_ps(within + v), limit, _CMP_LE_OQ);
      if (_mm256_movemask_ps(inside) == 0) continue;
      cost = _mm256_or_ps(_mm256_and_ps(inside, cost), _mm256_andnot_ps(inside, inf));
    }
    const __m256 bound = _mm256_set1_ps(best_cost);
    for (std::size_t k = 0; k < K && _mm256_movemask_ps(_mm256_cmp_ps(cost, bound, _CMP_LT_OQ)) != 0; ++k) {
      const __m256 t = _mm256_loadu_ps(rows[k] + v);
      const __m256 d = _mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_set1_ps(want[k]), t));
      const __m256 unreachable = _mm256_cmp_ps(t, inf, _CMP_EQ_OQ);
      __m256 g = _mm256_or_ps(_mm256_and_ps(unreachable, far), _mm256_andnot_ps(unreachable, d));
      if (weight) g = _mm256_mul_ps(_mm256_set1_ps((*weight)[k]), g);
      cost = _mm256_add_ps(cost, g);
    }
    alignas(32) float lane[8];
    _mm256_store_ps(lane, cost);
    for (int l = 0; l < 8; ++l) take(v + l, lane[l]);
  }
  return v;
}

#endif

// argmin over every target vertex of prior + sum_k weight[k] |want[k] - rows[k][v]| (weight 1 if none),
// with early exit per vertex. `within`: if given, only the vertices v with within[v] <= radius are tried;
// `exclusion`: vertices it excludes are never chosen. The polishing's inner loop (a fifth of a SCAPE
// pair's time): eight consecutive vertices at once with AVX2 (avx2_blocks), four with SSE2 (the rest,
// or all without AVX2), their rows' values consecutive floats. Each lane adds the same terms in the same order as the scalar loop (mulps and addps round as mulss
// and addss), a block stops once every lane has reached the best cost before it, and its lanes are
// then taken in vertex order, so the argmin is the scalar loop's, bit for bit.
// `hint`: a vertex that may be chosen (the image's current place), whose cost bounds the argmin's from
// the first block on: best_cost starts just above it (the least float greater), so every vertex that
// can still win or tie is taken as before and the argmin is the same, but the blocks before the
// optimum stop as early as those after it.
int best_vertex(int VT, const std::vector<float>& want, const std::vector<const float*>& rows,
                const std::vector<float>* weight = nullptr, const float* within = nullptr, float radius = 0,
                const Exclusion* exclusion = nullptr, const HksPrior* prior = nullptr, int hint = -1) {
  int best = -1;
  float best_cost = std::numeric_limits<float>::infinity();
  const std::size_t K = want.size();
  if (hint >= 0 && hint < VT && !(within && !(within[hint] <= radius)) && !(exclusion && exclusion->excludes(hint))) {
    // The lanes' sum, term by term in the same order (no early exit).
    float cost = prior ? prior->scale * std::abs(prior->f_s - prior->f[hint]) : 0.0f;
    for (std::size_t k = 0; k < K; ++k) cost += (weight ? (*weight)[k] : 1.0f) * gap(want[k], rows[k][hint]);
    if (std::isfinite(cost)) best_cost = std::nextafter(cost, std::numeric_limits<float>::infinity());
  }
  auto take = [&](int v, float cost) {
    if (cost < best_cost && !(exclusion && exclusion->excludes(v))) {
      best_cost = cost;
      best = v;
    }
  };
  int v = 0;
#if defined(REODESIC_AVX2_FORMS)
  if (avx2_enabled()) v = avx2_blocks(VT, want, rows, weight, within, radius, prior, best_cost, take);
#endif
#if defined(__SSE2__)
  const __m128 sign = _mm_set1_ps(-0.0f), inf = _mm_set1_ps(std::numeric_limits<float>::infinity()),
               far = _mm_set1_ps(kFar), limit = _mm_set1_ps(radius);
  for (; v + 4 <= VT; v += 4) {  // after the AVX2 blocks, at most one
    // Lanes outside the ball start at infinity: they neither keep the block going nor win.
    __m128 cost = _mm_setzero_ps();
    if (prior) cost = _mm_mul_ps(_mm_set1_ps(prior->scale), _mm_andnot_ps(sign, _mm_sub_ps(_mm_set1_ps(prior->f_s), _mm_loadu_ps(prior->f + v))));
    if (within) {
      const __m128 inside = _mm_cmple_ps(_mm_loadu_ps(within + v), limit);
      if (_mm_movemask_ps(inside) == 0) continue;
      cost = _mm_or_ps(_mm_and_ps(inside, cost), _mm_andnot_ps(inside, inf));
    }
    const __m128 bound = _mm_set1_ps(best_cost);
    for (std::size_t k = 0; k < K && _mm_movemask_ps(_mm_cmplt_ps(cost, bound)) != 0; ++k) {
      const __m128 t = _mm_loadu_ps(rows[k] + v);
      const __m128 d = _mm_andnot_ps(sign, _mm_sub_ps(_mm_set1_ps(want[k]), t));
      // gap(): an unreachable vertex (t infinite) costs kFar.
      const __m128 unreachable = _mm_cmpeq_ps(t, inf);
      __m128 g = _mm_or_ps(_mm_and_ps(unreachable, far), _mm_andnot_ps(unreachable, d));
      if (weight) g = _mm_mul_ps(_mm_set1_ps((*weight)[k]), g);
      cost = _mm_add_ps(cost, g);
    }
    alignas(16) float lane[4];
    _mm_store_ps(lane, cost);
    for (int l = 0; l < 4; ++l) take(v + l, lane[l]);
  }
#endif
  for (; v < VT; ++v) {
    if (within && !(within[v] <= radius)) continue;
    float cost = prior ? prior->scale * std::abs(prior->f_s - prior->f[v]) : 0.0f;
    if (weight)
      for (std::size_t k = 0; k < K && cost < best_cost; ++k) cost += (*weight)[k] * gap(want[k], rows[k][v]);
    else
      for (std::size_t k = 0; k < K && cost < best_cost; ++k) cost += gap(want[k], rows[k][v]);
    take(v, cost);
  }
  return best;
}

// Every pair (i < j) of `polished`'s matches with their g_S, g_T and HKS disagreements: what the fold
// rules read (T needs rows from the matches' targets).
template <class Visit>
void for_each_pair(const ShapeData& S, const ShapeData& T, const SparseMap& polished, Visit&& visit) {
  require_hks(S, T);
  for (std::size_t i = 0; i < polished.size(); ++i) {
    const VertexMatch& a = polished[i];
    const double* row = T.row(a.target);
    const double da = std::abs(S.hks[a.source] - T.hks[a.target]);
    for (std::size_t j = i + 1; j < polished.size(); ++j) {
      const VertexMatch& b = polished[j];
      visit(static_cast<int>(i), static_cast<int>(j), S.g(a.source, b.source), row[b.target], da,
            std::abs(S.hks[b.source] - T.hks[b.target]));
    }
  }
}

}  // namespace

double sided_distortion(const ShapeData& S, const ShapeData& T, const SparseMap& polished, int sign) {
  double sum = 0;
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < polished.size(); ++i) {
    const double* row = T.row(polished[i].target);
    for (std::size_t j = i + 1; j < polished.size(); ++j, ++pairs) {
      const double gt = row[polished[j].target];
      const double diff = std::isfinite(gt) ? sign * (S.g(polished[i].source, polished[j].source) - gt) : kFar;
      sum += std::max(0.0, diff);
    }
  }
  return pairs > 0 ? 2 * sum / static_cast<double>(pairs) : 0.0;
}

int fold_count(const ShapeData& S, const ShapeData& T, const SparseMap& polished, const PolishOptions& options) {
  const double fs = options.fold_source_radii * S.sampling_radius, ft = options.fold_target_radii * T.sampling_radius;
  int folds = 0;
  for_each_pair(S, T, polished, [&](int, int, double gs, double gt, double da, double db) {
    folds += decided_fold(gs, gt, da, db, fs, ft, options);
  });
  return folds;
}

std::vector<std::pair<int, int>> mirror_folds(const ShapeData& S, const ShapeData& T, const SparseMap& polished,
                                              const PolishOptions& options) {
  const double fs = options.mirror_source_radii * S.sampling_radius, ft = options.fold_target_radii * T.sampling_radius;
  const double guard_fs = options.fold_source_radii * S.sampling_radius;
  std::vector<std::pair<int, int>> out;
  for_each_pair(S, T, polished, [&](int i, int j, double gs, double gt, double da, double db) {
    if (gs >= fs && gt < ft && !decided_fold(gs, gt, da, db, guard_fs, ft, options)) out.push_back({i, j});
  });
  return out;
}

PolishResult polish_samples(const ShapeData& S, ShapeData& T, const SparseMap& start, const PolishOptions& options,
                            PolishRowCache* shared, const std::vector<Apart>& apart) {
  return polish_points(S, T, S.samples.sources, start, options, shared, apart);
}

PolishResult polish_points(const ShapeData& S, ShapeData& T, const std::vector<int>& points, const SparseMap& start,
                           const PolishOptions& options, PolishRowCache* shared, const std::vector<Apart>& apart) {
  const int N = static_cast<int>(points.size()), VT = T.num_vertices();
  auto point = [&](int i) { return points[static_cast<std::size_t>(i)]; };
  if (options.fold_guard) require_hks(S, T);
  PolishResult out;
  // g_S between the points.
  std::vector<float> gs(static_cast<std::size_t>(N) * N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) gs[static_cast<std::size_t>(i) * N + j] = static_cast<float>(S.g(point(i), point(j)));

  // First images: Eq. (10) with L1 against the start map, over the whole target.
  std::vector<int> image(static_cast<std::size_t>(N), 0);
  {
    std::vector<const double*> rows_d;
    for (const VertexMatch& m : start) rows_d.push_back(T.row(m.target));
    std::vector<std::vector<float>> rows_f(start.size(), std::vector<float>(static_cast<std::size_t>(VT)));
    tbb::parallel_for(std::size_t{0}, start.size(), [&](std::size_t k) {
      for (int v = 0; v < VT; ++v) rows_f[k][static_cast<std::size_t>(v)] = std::isfinite(rows_d[k][v]) ? static_cast<float>(rows_d[k][v]) : PolishRowCache::kInf;
    });
    std::vector<const float*> rows;
    for (const auto& r : rows_f) rows.push_back(r.data());
    tbb::parallel_for(0, N, [&](int i) {
      std::vector<float> want;
      int hint = -1;  // the start map's own image of the point, if it has one, bounds the search
      for (const VertexMatch& m : start) {
        want.push_back(static_cast<float>(S.g(m.source, point(i))));
        if (m.source == point(i) && hint < 0) hint = m.target;
      }
      image[static_cast<std::size_t>(i)] = std::max(0, best_vertex(VT, want, rows, nullptr, nullptr, 0, nullptr, nullptr, hint));
    });
  }

  const double wpow = options.weight_power;
  const float sigma = static_cast<float>(options.weight_sigma_radii * S.sampling_radius);
  // The pair weights, once (they depend on g_S alone).
  std::vector<float> wt(gs.size());
  for (std::size_t k = 0; k < gs.size(); ++k) wt[k] = static_cast<float>(std::pow(sigma / (gs[k] + sigma), wpow));
  const float local_radius = static_cast<float>(options.local_radius * T.sampling_radius);
  const float fold_source = static_cast<float>(options.fold_source_radii * S.sampling_radius);
  const float fold_target = static_cast<float>(options.fold_target_radii * T.sampling_radius);
  std::optional<PolishRowCache> own;
  if (!shared) own.emplace(T);
  PolishRowCache& cache = shared ? *shared : *own;
  // PolishOptions::shortcut_sign: whether pair (i, j) lies beyond the shortcut cap at images `img`.
  const float shortcut_cap = static_cast<float>(options.shortcut_cap_radii * T.sampling_radius);
  const float shortcut_sign = static_cast<float>(options.shortcut_sign);
  auto beyond_cap = [&](float g_s, float g_t) {
    return shortcut_sign != 0 && std::isfinite(g_t) && shortcut_sign * (g_t - g_s) > shortcut_cap;
  };
  auto pair_cost = [&](float g_s, float g_t) { return beyond_cap(g_s, g_t) ? shortcut_cap : gap(g_s, g_t); };
  // PolishOptions::hks_weight: sample i's image v costs hks_scale[i] |f_S(s_i) - f_T(v)| on top of its
  // weighted distance terms, hks_scale[i] = hks_weight x (the sum of i's pair weights) x the target's
  // sampling radius / 0.1 (Section 4.8's HKS tolerance): a disagreement of 0.1 costs as much as every
  // pair being hks_weight sampling radii off.
  const bool hks_prior = options.hks_weight > 0;
  std::vector<float> f_target, f_source(static_cast<std::size_t>(N), 0.0f), hks_scale(static_cast<std::size_t>(N), 0.0f);
  if (hks_prior) {
    require_hks(S, T);
    f_target.resize(static_cast<std::size_t>(VT));
    for (int v = 0; v < VT; ++v) f_target[static_cast<std::size_t>(v)] = static_cast<float>(T.hks[v]);
    for (int i = 0; i < N; ++i) {
      double weights = 0;
      for (int j = 0; j < N; ++j)
        if (j != i) weights += wt[static_cast<std::size_t>(i) * N + j];
      f_source[static_cast<std::size_t>(i)] = static_cast<float>(S.hks[point(i)]);
      hks_scale[static_cast<std::size_t>(i)] = static_cast<float>(options.hks_weight * weights * T.sampling_radius / 0.1);
    }
  }
  auto prior_cost = [&](int i, int v) {
    return hks_prior ? hks_scale[static_cast<std::size_t>(i)] * std::abs(f_source[static_cast<std::size_t>(i)] - f_target[static_cast<std::size_t>(v)]) : 0.0f;
  };
  auto distortion_of = [&](const std::vector<int>& img, std::vector<double>& residual) {
    residual.assign(static_cast<std::size_t>(N), 0.0);
    double total = 0;
    for (int i = 0; i < N; ++i) {
      const float* row = cache.row(img[static_cast<std::size_t>(i)]);
      double sum = prior_cost(i, img[static_cast<std::size_t>(i)]);
      for (int j = 0; j < N; ++j)
        if (j != i) sum += wt[static_cast<std::size_t>(i) * N + j] * pair_cost(gs[static_cast<std::size_t>(i) * N + j], row[img[static_cast<std::size_t>(j)]]);
      residual[static_cast<std::size_t>(i)] = sum / std::max(1, N - 1);
      total += residual[static_cast<std::size_t>(i)];
    }
    return total / std::max(1, N);
  };

  auto disagreement = [&](int i, int image_i) { return std::abs(S.hks[point(i)] - T.hks[image_i]); };
  // With the guard, a configuration with a fold (one the rule decides) is never kept as the best while
  // one without has been seen: the folded start usually has the lower objective (that is how it held).
  const float apart_radius = static_cast<float>(options.apart_radii * T.sampling_radius);
  auto folded = [&](const std::vector<int>& img) {
    for (const Apart& a : apart)
      if (cache.row(img[static_cast<std::size_t>(a.keeper)])[img[static_cast<std::size_t>(a.leaver)]] < apart_radius) return true;
    if (!options.fold_guard) return false;
    for (int i = 0; i < N; ++i) {
      const float* row = cache.row(img[static_cast<std::size_t>(i)]);
      const double di = disagreement(i, img[static_cast<std::size_t>(i)]);
      for (int j = i + 1; j < N; ++j)
        if (decided_fold(gs[static_cast<std::size_t>(i) * N + j], row[img[static_cast<std::size_t>(j)]], di,
                         disagreement(j, img[static_cast<std::size_t>(j)]), fold_source, fold_target, options))
          return true;
    }
    return false;
  };
  cache.require(image);
  std::vector<double> residual;
  double current = distortion_of(image, residual);
  bool best_folded = folded(image);
  std::vector<int> best_image = image;
  std::vector<double> best_residual = residual;
  double best = current;
  std::vector<std::vector<int>> inputs;  // the images each sweep started from
  for (int sweep = 0; options.enabled && sweep < options.max_sweeps; ++sweep) {
    // Jacobi: every image moves against the others' positions of the previous sweep (deterministic
    // under any thread count).
    std::vector<int> next(image.size());
    tbb::parallel_for(0, N, [&](int i) {
      if (options.alternate_halves && i % 2 != sweep % 2) {
        next[static_cast<std::size_t>(i)] = image[static_cast<std::size_t>(i)];
        return;
      }
      std::vector<float> want, weight;
      std::vector<const float*> rows;
      Exclusion exclusion{.keepers = {}, .forced = {}, .forced_radius = apart_radius, .radius = fold_target, .f_source = options.fold_guard ? S.hks[point(i)] : 0.0,
                          .f_target = &T.hks, .options = &options};
      for (const Apart& a : apart)
        if (a.leaver == i) exclusion.forced.push_back(cache.row(image[static_cast<std::size_t>(a.keeper)]));
      const float* own_row = shortcut_sign != 0 ? cache.row(image[static_cast<std::size_t>(i)]) : nullptr;
      for (int j = 0; j < N; ++j)
        if (j != i) {
          // A pair beyond the shortcut cap has no pull on this sweep's move (it costs the cap).
          if (own_row && beyond_cap(gs[static_cast<std::size_t>(i) * N + j], own_row[image[static_cast<std::size_t>(j)]])) continue;
          want.push_back(gs[static_cast<std::size_t>(i) * N + j]);
          weight.push_back(wt[static_cast<std::size_t>(i) * N + j]);
          rows.push_back(cache.row(image[static_cast<std::size_t>(j)]));
          if (options.fold_guard && want.back() >= fold_source)
            exclusion.keepers.push_back({rows.back(), disagreement(j, image[static_cast<std::size_t>(j)])});
        }
      const Exclusion* ex = options.fold_guard || !exclusion.forced.empty() ? &exclusion : nullptr;
      const HksPrior prior{f_target.data(), f_source[static_cast<std::size_t>(i)], hks_scale[static_cast<std::size_t>(i)]};
      const HksPrior* pr = hks_prior ? &prior : nullptr;
      // The first sweep (with alternate halves, the first of each half) searches the whole target (an
      // image may be far off); later ones the geodesic ball of `local_radius` around the current image,
      // which is where a converging image moves.
      const int here = image[static_cast<std::size_t>(i)];
      const int v = sweep < (options.alternate_halves ? 2 : 1) ? best_vertex(VT, want, rows, &weight, nullptr, 0, ex, pr, here)
                               : best_vertex(VT, want, rows, &weight, cache.row(here), local_radius, ex, pr, here);
      next[static_cast<std::size_t>(i)] = v < 0 ? image[static_cast<std::size_t>(i)] : v;
    });
    int moved = 0;
    for (int i = 0; i < N; ++i) moved += next[static_cast<std::size_t>(i)] != image[static_cast<std::size_t>(i)];
    out.sweeps = sweep + 1;
    // With alternate halves, converged once neither half moves.
    const int moved_before = out.moved_last;
    out.moved_last = moved;
    if (moved == 0 && (!options.alternate_halves || (sweep > 0 && moved_before == 0))) break;
    // Jacobi sweeps often end in a cycle: two groups of images trading places every sweep, or with
    // alternate halves a period of four sweeps (SCAPE 003->004's 300 fine anchors from sweep 14 of
    // 30 on). A local sweep's moves depend only on the images it starts from and, with alternate
    // halves, on which half moves, so once the next sweep would start where an earlier local sweep of
    // the same half did, every configuration of the cycle has been scored and nothing new can come:
    // stop (the same result, fewer sweeps and Dijkstra rows). Also, as before, where it would start
    // from the images of two sweeps ago, whichever sweep that was.
    inputs.push_back(image);
    const int first_local = options.alternate_halves ? 2 : 1, period = options.alternate_halves ? 2 : 1;
    bool repeats = false;
    for (int t = sweep - 1; !repeats && t >= 0; t -= period)
      repeats = (t == sweep - 1 || t >= first_local) && next == inputs[static_cast<std::size_t>(t)];
    if (repeats) break;
    image = std::move(next);
    cache.require(image);
    current = distortion_of(image, residual);
    const bool now_folded = folded(image);
    // Jacobi moves can overshoot together; keep the best configuration seen (without a fold if any).
    if ((current < best && (now_folded <= best_folded)) || (best_folded && !now_folded)) {
      best = current;
      best_folded = now_folded;
      best_image = image;
      best_residual = residual;
    }
  }
  cache.require(best_image);
  for (int i = 0; i < N; ++i) out.map.push_back({point(i), best_image[static_cast<std::size_t>(i)], 0});
  {
    double plain = 0;
    for (int i = 0; i < N; ++i) {
      const float* row = cache.row(best_image[static_cast<std::size_t>(i)]);
      for (int j = 0; j < N; ++j)
        if (j != i) plain += gap(gs[static_cast<std::size_t>(i) * N + j], row[best_image[static_cast<std::size_t>(j)]]);
    }
    out.distortion = plain / std::max(1, N * (N - 1));
    out.objective = best;
  }
  out.residual = std::move(best_residual);
  // The dense stage reads the final images' rows from T: widened from the cache, not recomputed.
  for (int v : best_image) {
    if (T.has_row(v)) continue;  // a sample's, an anchor's, or an earlier run's
    const float* row = cache.row(v);
    std::vector<double> wide(static_cast<std::size_t>(VT));
    for (int w = 0; w < VT; ++w) wide[static_cast<std::size_t>(w)] = std::isfinite(row[w]) ? row[w] : kUnreachable;
    T.add_row(v, std::move(wide));
  }
  return out;
}

std::vector<int> farthest_points_beyond_samples(ShapeData& S, int total) {
  std::vector<int> points = S.samples.sources;
  const int VS = S.num_vertices();
  // Distance to the nearest point so far; vertices no sample reaches (other components) stay out.
  std::vector<double> nearest(static_cast<std::size_t>(VS), kUnreachable);
  for (int p : points) {
    const double* row = S.row(p);
    for (int v = 0; v < VS; ++v) nearest[static_cast<std::size_t>(v)] = std::min(nearest[static_cast<std::size_t>(v)], row[v]);
  }
  // Each new point lowers `nearest` only within its own Voronoi cell, so a Dijkstra from it that stops
  // wherever it does not improve on `nearest` updates the field exactly (`nearest` obeys the triangle
  // inequality along edges, so no better path runs through a vertex it does not improve) at the cost
  // of the cell (about #V / total vertices), not of the shape. The full rows are computed afterwards,
  // in parallel.
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  const EdgeGraph& g = S.graph;
  while (static_cast<int>(points.size()) < total) {
    int far = -1;
    for (int v = 0; v < VS; ++v)
      if (std::isfinite(nearest[static_cast<std::size_t>(v)]) && nearest[static_cast<std::size_t>(v)] > 0 &&
          (far < 0 || nearest[static_cast<std::size_t>(v)] > nearest[static_cast<std::size_t>(far)]))
        far = v;
    if (far < 0) break;  // every vertex of the component is a point already
    points.push_back(far);
    nearest[static_cast<std::size_t>(far)] = 0;
    queue.push({0.0, far});
    while (!queue.empty()) {
      const auto [d, u] = queue.top();
      queue.pop();
      if (d > nearest[static_cast<std::size_t>(u)]) continue;  // a stale entry
      for (int e = g.offsets[static_cast<std::size_t>(u)]; e < g.offsets[static_cast<std::size_t>(u) + 1]; ++e) {
        const int w = g.neighbors[static_cast<std::size_t>(e)];
        const double dw = d + g.lengths[static_cast<std::size_t>(e)];
        if (dw < nearest[static_cast<std::size_t>(w)]) {
          nearest[static_cast<std::size_t>(w)] = dw;
          queue.push({dw, w});
        }
      }
    }
  }
  S.ensure_rows(points);
  return points;
}

int undo_mirror_folds(const ShapeData& S, ShapeData& T, PolishResult& polished, const PolishOptions& options,
                      int rounds, PolishRowCache* cache) {
  std::vector<Apart> apart;
  int undone = 0;
  for (; undone < rounds; ++undone) {
    const auto folds = mirror_folds(S, T, polished.map, options);
    if (folds.empty()) break;
    const auto [i, j] = folds.front();
    std::vector<Apart> a = apart, b = apart;
    a.push_back({i, j});
    b.push_back({j, i});
    PolishResult pa = polish_samples(S, T, polished.map, options, cache, a);
    PolishResult pb = polish_samples(S, T, polished.map, options, cache, b);
    // A way that leaves a fold the HKS decides (the guard's kind) is no way out: the map stays as it is
    // unless at least one way has none (TOSCA remeshed cat1 -> cat2: both ways put a far sample on
    // another's place, 5.14 -> 5.37 when the lower objective was taken anyway).
    const bool ok_a = fold_count(S, T, pa.map, options) == 0, ok_b = fold_count(S, T, pb.map, options) == 0;
    if (!ok_a && !ok_b) break;
    const bool first = ok_a && (!ok_b || pa.objective <= pb.objective);
    polished = first ? std::move(pa) : std::move(pb);
    apart = first ? std::move(a) : std::move(b);
  }
  return undone;
}

}  // namespace reodesic
