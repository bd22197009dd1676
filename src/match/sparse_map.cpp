#include "reodesic/match/sparse_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "reodesic/core/errors.h"
#include "reodesic/core/simd.h"
#include "reodesic/spectral/spectrum.h"

namespace reodesic {

SamplePaths::SamplePaths(const ShapeData& shape, int path_vertices) : N_(shape.num_samples()), U_(path_vertices) {
  if (U_ < 2) throw InvalidInputError("U (path vertices) must be at least 2");
  vertices_.assign(static_cast<std::size_t>(N_) * N_ * U_, -1);
  for (int i = 0; i < N_; ++i)
    for (int l = i + 1; l < N_; ++l) {
      // The shortest path from s_i to s_l, read from s_i's Dijkstra tree.
      const std::vector<int> p = shape.samples.path(i, shape.sample_vertex(l));
      if (p.empty()) continue;
      std::vector<double> arc(p.size(), 0.0);
      for (std::size_t k = 1; k < p.size(); ++k)
        arc[k] = arc[k - 1] + (shape.mesh.V.row(p[k]) - shape.mesh.V.row(p[k - 1])).norm();
      int* fwd = &vertices_[(static_cast<std::size_t>(i) * N_ + l) * U_];
      int* bwd = &vertices_[(static_cast<std::size_t>(l) * N_ + i) * U_];
      std::size_t k = 0;
      for (int u = 0; u < U_; ++u) {
        // The path vertex closest in arc length to u / (U - 1) of the way.
        const double want = arc.back() * u / (U_ - 1);
        while (k + 1 < p.size() && std::abs(arc[k + 1] - want) <= std::abs(arc[k] - want)) ++k;
        fwd[u] = p[k];
      }
      fwd[0] = p.front();
      fwd[U_ - 1] = p.back();
      for (int u = 0; u < U_; ++u) bwd[u] = fwd[U_ - 1 - u];
    }
  std::vector<int> on_path;
  for (int v : vertices_)
    if (v >= 0) on_path.push_back(v);
  std::sort(on_path.begin(), on_path.end());
  on_path.erase(std::unique(on_path.begin(), on_path.end()), on_path.end());
  slot_.assign(static_cast<std::size_t>(shape.num_vertices()), -1);
  for (std::size_t k = 0; k < on_path.size(); ++k) slot_[static_cast<std::size_t>(on_path[k])] = static_cast<int>(k);
  const std::vector<int> refs(shape.samples.sources.begin(), shape.samples.sources.end());
  times_ = shape.heat_times.size();
  heat_.assign(on_path.size() * static_cast<std::size_t>(N_) * times_, 0.0);
  for (std::size_t t = 0; t < times_; ++t) {
    const Eigen::MatrixXd block = heat_kernel_block(shape.spectrum, shape.heat_times[t], on_path, refs);
    for (Eigen::Index k = 0; k < block.rows(); ++k)
      for (Eigen::Index c = 0; c < block.cols(); ++c)
        heat_[(static_cast<std::size_t>(k) * static_cast<std::size_t>(N_) + static_cast<std::size_t>(c)) * times_ + t] = block(k, c);
  }
}

const int* SamplePaths::path(int i, int l) const {
  const int* p = &vertices_[(static_cast<std::size_t>(i) * N_ + l) * U_];
  return p[0] < 0 ? nullptr : p;
}

bool endpoint_compatible(const ShapeData& S, const ShapeData& T, const SparseMap& triplet, int s, int t,
                         const SparseOptions& options) {
  const FilterOptions& f = options.filter;
  if (f.hks_filter && std::abs(S.hks[s] - T.hks[t]) > f.hks_tolerance) return false;
  if (f.reodesic_filter) {
    const double slack = f.ratio_slack_edges * T.mean_edge;
    for (const VertexMatch& m : triplet) {
      // Eq. (11): reodesic distances from the endpoints to each triplet vertex, through the triplet.
      const DistancePair d = compared_distances(S, T, triplet, s, m.source, t, m.target, options.distance);
      if (!ratio_compatible(d.source, d.target, f.rho, slack)) return false;
    }
  }
  return true;
}

namespace {

// Augmented-path vectors (Eq. 9) for every ordered sample pair whose path exists and is `wanted`:
// U vectors of D entries each, unit length.
class PathVectors {
 public:
  PathVectors(const ShapeData& shape, const SamplePaths& paths, const std::vector<int>& triplet_rows,
              const std::vector<char>& wanted_pair, bool heat)
      : N_(shape.num_samples()), U_(paths.path_vertices()) {
    if (heat && !paths.has_heat())
      throw Error("internal: heat vectors need the sample paths built after ShapeData::set_heat_times");
    const int T = heat ? static_cast<int>(shape.heat_times.size()) : 1;
    D_ = 5 * T;
    stride_ = (D_ + 7) / 8 * 8;  // zero-padded to whole AVX registers (linf() below)
    data_.assign(static_cast<std::size_t>(N_) * N_ * U_ * stride_, 0.0f);
    for (int i = 0; i < N_; ++i)
      for (int l = 0; l < N_; ++l) {
        if (i == l || !wanted_pair[static_cast<std::size_t>(i) * N_ + l]) continue;
        const int* p = paths.path(i, l);
        if (!p) continue;
        const int refs[5] = {i, l, triplet_rows[0], triplet_rows[1], triplet_rows[2]};
        for (int u = 0; u < U_; ++u) {
          float* h = at(i, l, u);
          double norm2 = 0;
          for (int r = 0; r < 5; ++r)
            for (int t = 0; t < T; ++t) {
              // heat: k_tau(p_u, r) (Eq. 9); geodesic: d(r, p_u) (the r_pu of Section 4.6)
              const double value = heat ? paths.heat(t, p[u], refs[r])
                                        : shape.samples.dist(refs[r], p[u]);
              h[r * T + t] = static_cast<float>(value);
              norm2 += value * value;
            }
          const double inv = norm2 > 0 ? 1.0 / std::sqrt(norm2) : 0.0;
          for (int d = 0; d < D_; ++d) h[d] = static_cast<float>(h[d] * inv);
        }
      }
  }
  float* at(int i, int l, int u) { return &data_[((static_cast<std::size_t>(i) * N_ + l) * U_ + u) * stride_]; }
  const float* at(int i, int l, int u) const {
    return &data_[((static_cast<std::size_t>(i) * N_ + l) * U_ + u) * stride_];
  }
  int stride() const { return stride_; }  // floats from one vector to the next (D_ and zeros)

 private:
  int N_, U_, D_ = 0, stride_ = 0;
  std::vector<float> data_;
};

#if defined(REODESIC_AVX2_FORMS)
__attribute__((target("avx2"))) float linf_avx2(const float* a, const float* b, int stride) {
  const __m256 sign = _mm256_set1_ps(-0.0f);
  __m256 m = _mm256_setzero_ps();
  for (int d = 0; d < stride; d += 8)
    m = _mm256_max_ps(_mm256_andnot_ps(sign, _mm256_sub_ps(_mm256_loadu_ps(a + d), _mm256_loadu_ps(b + d))), m);
  __m128 h = _mm_max_ps(_mm256_castps256_ps128(m), _mm256_extractf128_ps(m, 1));
  h = _mm_max_ps(h, _mm_shuffle_ps(h, h, _MM_SHUFFLE(2, 3, 0, 1)));
  h = _mm_max_ps(h, _mm_shuffle_ps(h, h, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm_cvtss_f32(h);
}
#endif

// ||a - b||_inf over `stride` floats (a multiple of 8; the padding is zero in both, so it adds nothing).
// The maximum is exact whatever the order, so the SSE and AVX2 forms return the scalar loop's value
// bit for bit and the sparse maps do not depend on which runs. It is the sparse stage's inner loop:
// about 40 % of a TOPKIDS pair's time, where the ratio filter is off and far more target paths are
// compared (kid01 -> kid00: 356 million calls, 5.4 of a path's 10 vertices before the early exit).
inline float linf(const float* a, const float* b, int stride, bool avx2) {
#if defined(REODESIC_AVX2_FORMS)
  if (avx2) return linf_avx2(a, b, stride);
#else
  (void)avx2;
#endif
#if defined(__SSE2__)
  const __m128 sign = _mm_set1_ps(-0.0f);
  __m128 m = _mm_setzero_ps();
  for (int d = 0; d < stride; d += 4)
    // maxps returns its second operand when either is NaN, as std::max(out, x) keeps `out`.
    m = _mm_max_ps(_mm_andnot_ps(sign, _mm_sub_ps(_mm_loadu_ps(a + d), _mm_loadu_ps(b + d))), m);
  m = _mm_max_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
  m = _mm_max_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm_cvtss_f32(m);
#else
  float out = 0;
  for (int d = 0; d < stride; ++d) out = std::max(out, std::abs(a[d] - b[d]));
  return out;
#endif
}

}  // namespace

SparseResult sparse_map_from_triplet(const ShapeData& S, const ShapeData& T, const SamplePaths& PS,
                                     const SamplePaths& PT, const SparseMap& triplet, const SparseOptions& options) {
  const int N = S.num_samples(), NT = T.num_samples();
  if (NT != N) throw InvalidInputError("both shapes need the same number of samples");
  const int U = options.path_vertices;
  std::vector<int> rows_s, rows_t;
  for (const VertexMatch& m : triplet) {
    rows_s.push_back(S.sample_row(m.source));
    rows_t.push_back(T.sample_row(m.target));
    if (rows_s.back() < 0 || rows_t.back() < 0) throw Error("internal: sparse triplet must be samples");
  }

  // Section 4.8: which endpoint matches (s_i, t_j) survive the filters.
  std::vector<std::vector<int>> compatible(static_cast<std::size_t>(N));
  std::vector<char> target_used(static_cast<std::size_t>(N), 0);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      if (endpoint_compatible(S, T, triplet, S.sample_vertex(i), T.sample_vertex(j), options)) {
        compatible[static_cast<std::size_t>(i)].push_back(j);
        target_used[static_cast<std::size_t>(j)] = 1;
      }

  std::vector<char> wanted_s(static_cast<std::size_t>(N) * N, 0), wanted_t(static_cast<std::size_t>(N) * N, 0);
  for (int i = 0; i < N; ++i)
    for (int l = i + 1; l < N; ++l)
      wanted_s[static_cast<std::size_t>(i) * N + l] =
          !compatible[static_cast<std::size_t>(i)].empty() && !compatible[static_cast<std::size_t>(l)].empty();
  for (int j = 0; j < N; ++j)
    for (int m = 0; m < N; ++m)
      wanted_t[static_cast<std::size_t>(j) * N + m] = j != m && target_used[static_cast<std::size_t>(j)] && target_used[static_cast<std::size_t>(m)];
  const PathVectors HS(S, PS, rows_s, wanted_s, options.heat_vectors);
  const PathVectors HT(T, PT, rows_t, wanted_t, options.heat_vectors);
  const int stride = HS.stride();
  const bool avx2 = avx2_enabled();

  // Algorithm 1: the least dissimilar target path for each source path, fuzzy votes at its endpoints.
  std::vector<double> votes(static_cast<std::size_t>(N) * N, 0.0);
  for (int i = 0; i < N; ++i)
    for (int l = i + 1; l < N; ++l) {
      if (!wanted_s[static_cast<std::size_t>(i) * N + l] || !PS.path(i, l)) continue;
      double best = std::numeric_limits<double>::infinity();
      int best_j = -1, best_m = -1;
      for (int j : compatible[static_cast<std::size_t>(i)])
        for (int m : compatible[static_cast<std::size_t>(l)]) {
          if (j == m || !PT.path(j, m)) continue;
          double sum = 0;
          for (int u = 0; u < U && sum < best; ++u)
            sum += linf(HS.at(i, l, u), HT.at(j, m, u), stride, avx2);  // ||h_pu - h_qu||_inf (Section 4.6)
          if (sum < best) {
            best = sum;
            best_j = j;
            best_m = m;
          }
        }
      if (best_j < 0) continue;
      const double vote = 1.0 - best / U;  // 1 - delta, delta = minOvDissim / U
      votes[static_cast<std::size_t>(i) * N + best_j] += vote;
      votes[static_cast<std::size_t>(l) * N + best_m] += vote;
    }

  // Section 4.6.1: highest vote per source, then one source per target (the highest vote wins).
  std::vector<int> choice(static_cast<std::size_t>(N), -1);
  for (int i = 0; i < N; ++i) {
    double best = 0;
    for (int j = 0; j < N; ++j)
      if (votes[static_cast<std::size_t>(i) * N + j] > best) {
        best = votes[static_cast<std::size_t>(i) * N + j];
        choice[static_cast<std::size_t>(i)] = j;
      }
  }
  std::vector<int> owner(static_cast<std::size_t>(N), -1);
  for (int i = 0; i < N; ++i) {
    const int j = choice[static_cast<std::size_t>(i)];
    if (j < 0) continue;
    const int o = owner[static_cast<std::size_t>(j)];
    if (o < 0 || votes[static_cast<std::size_t>(i) * N + j] > votes[static_cast<std::size_t>(o) * N + j])
      owner[static_cast<std::size_t>(j)] = i;
  }
  SparseResult result;
  result.triplet = triplet;
  for (int i = 0; i < N; ++i) {
    const int j = choice[static_cast<std::size_t>(i)];
    if (j >= 0 && owner[static_cast<std::size_t>(j)] == i)
      result.map.push_back({S.sample_vertex(i), T.sample_vertex(j), votes[static_cast<std::size_t>(i) * N + j]});
  }
  result.distortion = isometric_distortion(S, T, result.map, triplet, options.distance).total;
  result.geodesic_distortion = isometric_distortion(S, T, result.map, triplet, DistanceKind::Geodesic).total;
  return result;
}

}  // namespace reodesic
