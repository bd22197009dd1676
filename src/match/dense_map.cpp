#include "reodesic/match/dense_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <cstdlib>

#include <nanoflann.hpp>
#include <tbb/parallel_for.h>

#include "reodesic/core/errors.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/spectral/spectrum.h"

namespace reodesic {
namespace {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A geodesic vector's entry: the distance to the anchor, 0 where it is unreachable.
float geodesic_entry(double d) { return static_cast<float>(std::isfinite(d) ? d : 0.0); }

void normalise_row(RowMatrixXf& H, int v) {
  const float n = H.row(v).norm();
  if (n > 0) H.row(v) /= n;
}

// Heat vectors of every vertex towards the anchors (Eq. 9 with phi'_robust in place of the triplet,
// Section 4.7), or geodesic vectors; each row scaled to unit length.
RowMatrixXf anchor_vectors(const ShapeData& shape, const std::vector<int>& anchors, bool heat, bool normalise) {
  const int V = shape.num_vertices();
  const int A = static_cast<int>(anchors.size());
  const int nt = heat ? static_cast<int>(shape.heat_times.size()) : 1;
  RowMatrixXf H(V, A * nt);
  if (heat) {
    for (int t = 0; t < nt; ++t) {
      const Eigen::MatrixXd K = heat_kernel_columns(shape.spectrum, shape.heat_times[static_cast<std::size_t>(t)], anchors);
      for (int a = 0; a < A; ++a) H.col(a * nt + t) = K.col(a).cast<float>();
    }
  } else {
    for (int a = 0; a < A; ++a) {
      const double* g = shape.row(anchors[static_cast<std::size_t>(a)]);
      for (int v = 0; v < V; ++v) H(v, a) = geodesic_entry(g[v]);
    }
  }
  if (normalise)
    for (int v = 0; v < V; ++v) normalise_row(H, v);
  return H;
}

float linf(const float* a, const float* b, int D, float bound) {
  float m = 0;
  for (int d = 0; d < D; ++d) {
    m = std::max(m, std::abs(a[d] - b[d]));
    if (m >= bound) return m;
  }
  return m;
}

// Trimmed mean absolute difference: the mean of the smallest `keep` share of |a_d - b_d|, so that a
// few wrong anchors (whose distances disagree everywhere) do not pull the match.
float trimmed_l1(const float* a, const float* b, int D, float keep) {
  thread_local std::vector<float> diff;
  diff.resize(static_cast<std::size_t>(D));
  for (int d = 0; d < D; ++d) diff[static_cast<std::size_t>(d)] = std::abs(a[d] - b[d]);
  const int k = std::max(1, static_cast<int>(keep * static_cast<float>(D)));
  if (k < D) std::nth_element(diff.begin(), diff.begin() + k, diff.end());
  float m = 0;
  for (int d = 0; d < k; ++d) m += diff[static_cast<std::size_t>(d)];
  return m / static_cast<float>(k);
}

// Weights of each row's anchors, w_k = (sigma / (a_k + sigma))^p normalised to sum 1: a near-isometry
// changes a geodesic distance in proportion to its length, so a far anchor's distance pins the vertex
// less precisely than a near one's. Once per vertex, not per compared pair.
void weight_row(const RowMatrixXf& H, RowMatrixXf& W, Eigen::Index v, float sigma, float power) {
  for (Eigen::Index d = 0; d < H.cols(); ++d) W(v, d) = std::pow(sigma / (H(v, d) + sigma), power);
  const float sum = W.row(v).sum();
  if (sum > 0) W.row(v) /= sum;
}
RowMatrixXf anchor_weights(const RowMatrixXf& H, float sigma, float power) {
  RowMatrixXf W(H.rows(), H.cols());
  for (Eigen::Index v = 0; v < H.rows(); ++v) weight_row(H, W, v, sigma, power);
  return W;
}

// Mean absolute difference weighted by the query's anchor weights (anchor_weights of a's row).
float weighted_l1(const float* a, const float* b, const float* w, int D) {
  float sum = 0;
  for (int d = 0; d < D; ++d) sum += w[d] * std::abs(a[d] - b[d]);
  return sum;
}

// The reodesic-ratio filter of Eq. (11) in index form: a vertex's geodesic distances to the three
// triplet vertices must each lie in the ratio band of the query's. Vertices sorted on the first
// distance hand over the band directly; the other two are checked per vertex.
class TripletIndex {
 public:
  // `sorted`: the vertices sorted for candidates(); compatible() alone needs no sorting (with
  // AnchorDistances the candidates come from AnchorSpaceIndex).
  TripletIndex(const ShapeData& shape, const std::array<int, 3>& anchors, bool sorted) : V_(shape.num_vertices()) {
    for (int k = 0; k < 3; ++k) g_[static_cast<std::size_t>(k)] = shape.row(anchors[static_cast<std::size_t>(k)]);
    if (!sorted) return;
    order_.resize(static_cast<std::size_t>(V_));
    std::iota(order_.begin(), order_.end(), 0);
    std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return g_[0][a] < g_[0][b]; });
    key_.resize(order_.size());
    for (std::size_t i = 0; i < order_.size(); ++i) key_[i] = g_[0][order_[i]];
  }
  std::array<double, 3> coords(int v) const { return {g_[0][v], g_[1][v], g_[2][v]}; }

  // Whether vertex w's three distances are ratio-compatible with `query` (Eq. 11 with the slack).
  bool compatible(const std::array<double, 3>& query, int w, double rho, double slack) const {
    for (int k = 0; k < 3; ++k)
      if (!ratio_compatible(query[static_cast<std::size_t>(k)], g_[static_cast<std::size_t>(k)][w], rho, slack)) return false;
    return true;
  }

  // Vertices w whose three distances are ratio-compatible with `query` (ascending vertex order).
  template <class Accept>
  void candidates(const std::array<double, 3>& query, double rho, double slack, Accept&& accept,
                  std::vector<int>& out) const {
    if (order_.size() != static_cast<std::size_t>(V_)) throw Error("internal: TripletIndex::candidates on an unsorted index");
    out.clear();
    if (!std::isfinite(query[0]) || !std::isfinite(query[1]) || !std::isfinite(query[2])) return;
    auto band = [&](double d) { return std::pair{rho * (d + slack) - slack, (d + slack) / rho - slack}; };
    const auto [lo, hi] = band(query[0]);
    const auto b1 = band(query[1]);
    const auto b2 = band(query[2]);
    auto first = std::lower_bound(key_.begin(), key_.end(), lo);
    for (auto it = first; it != key_.end() && *it <= hi; ++it) {
      const int w = order_[static_cast<std::size_t>(it - key_.begin())];
      const double x1 = g_[1][w], x2 = g_[2][w];
      if (x1 < b1.first || x1 > b1.second || x2 < b2.first || x2 > b2.second) continue;
      if (accept(w)) out.push_back(w);
    }
    std::sort(out.begin(), out.end());
  }

 private:
  int V_;
  std::array<const double*, 3> g_{};
  std::vector<int> order_;
  std::vector<double> key_;
};

// Nearest neighbours in the space of geodesic distances to a few anchors: for the AnchorDistances
// descriptor the right target vertex has (nearly) the same distances to every anchor, so the k nearest
// in the distances to the first kIndexAnchors distinct anchors are the candidates. This keeps the
// dense stage O(V log V) where the ratio box alone grows with V (a 52K-vertex TOSCA pair: 447 s).
class AnchorSpaceIndex {
 public:
  static constexpr int kIndexAnchors = 8;
  AnchorSpaceIndex(const ShapeData& shape, const std::vector<int>& anchors) : V_(shape.num_vertices()) {
    for (int a : anchors)
      if (static_cast<int>(dims_.size()) < kIndexAnchors && std::find(dims_.begin(), dims_.end(), a) == dims_.end())
        dims_.push_back(a);
    K_ = static_cast<int>(dims_.size());
    coords_.resize(static_cast<std::size_t>(V_) * static_cast<std::size_t>(K_));
    for (int k = 0; k < K_; ++k) {
      const double* g = shape.row(dims_[static_cast<std::size_t>(k)]);
      for (int v = 0; v < V_; ++v)
        coords_[static_cast<std::size_t>(v) * K_ + k] = static_cast<float>(std::isfinite(g[v]) ? g[v] : 1e6);
    }
    // With all kIndexAnchors dimensions (nearly always) the tree's dimension is a compile-time
    // constant: the same tree and the same neighbours, with the distance loops unrolled.
    if (K_ == kIndexAnchors) {
      full_ = std::make_unique<FullTree>(K_, *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
      full_->buildIndex();
    } else {
      tree_ = std::make_unique<Tree>(K_, *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
      tree_->buildIndex();
    }
  }
  // nanoflann's dataset interface
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(V_); }
  float kdtree_get_pt(std::size_t v, std::size_t k) const { return coords_[v * static_cast<std::size_t>(K_) + k]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }

  const float* point(int v) const { return &coords_[static_cast<std::size_t>(v) * K_]; }
  int size() const { return V_; }
  // The k nearest vertices of `query` (a point of the other shape's index, same anchor order).
  void nearest(const float* query, int k, std::vector<int>& out) const {
    std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
    std::vector<float> dist(static_cast<std::size_t>(k));
    const std::size_t n = full_ ? full_->knnSearch(query, static_cast<std::size_t>(k), idx.data(), dist.data())
                                : tree_->knnSearch(query, static_cast<std::size_t>(k), idx.data(), dist.data());
    out.assign(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(n));
    std::sort(out.begin(), out.end());
  }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, AnchorSpaceIndex>, AnchorSpaceIndex, -1>;
  using FullTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, AnchorSpaceIndex>, AnchorSpaceIndex, kIndexAnchors>;
  int V_ = 0, K_ = 0;
  std::vector<int> dims_;
  std::vector<float> coords_;
  std::unique_ptr<Tree> tree_;
  std::unique_ptr<FullTree> full_;
};

// DenseOptions::shortcut_sign: the anchor pairs the noise shortened (judged by the anchors' own
// matches), which anchors each vertex of either shape ignores for them, and per anchor both shapes'
// vertices sorted by their distance to it (the candidates of a vertex that ignores some).
class Shortcuts {
 public:
  Shortcuts(const ShapeData& S, const ShapeData& T, const std::vector<int>& as, const std::vector<int>& at,
            const DenseOptions& o)
      : A_(static_cast<int>(as.size())) {
    const double radii = o.shortcut_radii * std::max(S.sampling_radius, T.sampling_radius);
    pair_.assign(static_cast<std::size_t>(A_) * A_, 0);
    for (int a = 0; a < A_; ++a)
      for (int b = 0; b < A_; ++b) {
        const double gs = S.row(as[static_cast<std::size_t>(a)])[as[static_cast<std::size_t>(b)]];
        const double gt = T.row(at[static_cast<std::size_t>(a)])[at[static_cast<std::size_t>(b)]];
        const double noisy = o.shortcut_sign > 0 ? gs : gt, other = o.shortcut_sign > 0 ? gt : gs;
        const bool shortened = std::isfinite(noisy) && std::isfinite(other) && other - noisy > o.shortcut_relative * other + radii;
        pair_[static_cast<std::size_t>(a) * A_ + b] = shortened;
        pairs_ += shortened && a < b;
      }
    side_[0] = Side(S, as, *this);
    side_[1] = Side(T, at, *this);
  }
  int pairs() const { return pairs_; }
  // shape 0 = source, 1 = target
  bool ignores(int shape, int v, int a) const { return side_[shape].ignore[static_cast<std::size_t>(v) * A_ + a] != 0; }
  bool any(int shape, int v) const { return side_[shape].any[static_cast<std::size_t>(v)] != 0; }
  // Anchor a's vertices on `shape`, sorted by distance, and those distances.
  const std::vector<int>& order(int shape, int a) const { return side_[shape].order[static_cast<std::size_t>(a)]; }
  const std::vector<double>& key(int shape, int a) const { return side_[shape].key[static_cast<std::size_t>(a)]; }
  // The three nearest anchors of v that it does not ignore (distinct anchor vertices), nearest first.
  const std::array<int, 3>& near(int shape, int v) const { return side_[shape].near[static_cast<std::size_t>(v)]; }

 private:
  struct Side {
    std::vector<char> ignore, any;
    std::vector<std::array<int, 3>> near;
    std::vector<std::vector<int>> order;
    std::vector<std::vector<double>> key;
    Side() = default;
    Side(const ShapeData& X, const std::vector<int>& anchors, const Shortcuts& sc) {
      const int V = X.num_vertices(), A = sc.A_;
      ignore.assign(static_cast<std::size_t>(V) * A, 0);
      any.assign(static_cast<std::size_t>(V), 0);
      near.assign(static_cast<std::size_t>(V), {-1, -1, -1});
      tbb::parallel_for(tbb::blocked_range<int>(0, V, 256), [&](const tbb::blocked_range<int>& r) {
        std::vector<std::pair<double, int>> by(static_cast<std::size_t>(A));
        for (int v = r.begin(); v < r.end(); ++v) {
          for (int a = 0; a < A; ++a) by[static_cast<std::size_t>(a)] = {X.row(anchors[static_cast<std::size_t>(a)])[v], a};
          std::sort(by.begin(), by.end());
          // The two nearest anchor vertices (a repeated anchor counts once) say which pairs reach v.
          std::array<int, 2> first{-1, -1};
          for (const auto& [d, a] : by) {
            if (first[0] < 0) first[0] = a;
            else if (anchors[static_cast<std::size_t>(a)] != anchors[static_cast<std::size_t>(first[0])]) {
              first[1] = a;
              break;
            }
          }
          char* row = &ignore[static_cast<std::size_t>(v) * A];
          for (int k : first)
            if (k >= 0)
              for (int b = 0; b < A; ++b) row[b] |= sc.pair_[static_cast<std::size_t>(k) * A + b];
          any[static_cast<std::size_t>(v)] = std::any_of(row, row + A, [](char c) { return c != 0; });
          int n = 0;
          for (const auto& [d, a] : by) {
            if (n == 3) break;
            if (row[a] || !std::isfinite(d)) continue;
            bool repeat = false;
            for (int k = 0; k < n; ++k) repeat |= anchors[static_cast<std::size_t>(near[static_cast<std::size_t>(v)][static_cast<std::size_t>(k)])] == anchors[static_cast<std::size_t>(a)];
            if (!repeat) near[static_cast<std::size_t>(v)][static_cast<std::size_t>(n++)] = a;
          }
        }
      });
      order.resize(static_cast<std::size_t>(A));
      key.resize(static_cast<std::size_t>(A));
      tbb::parallel_for(0, A, [&](int a) {
        const double* g = X.row(anchors[static_cast<std::size_t>(a)]);
        std::vector<int>& o = order[static_cast<std::size_t>(a)];
        o.resize(static_cast<std::size_t>(V));
        std::iota(o.begin(), o.end(), 0);
        std::stable_sort(o.begin(), o.end(), [&](int x, int y) { return g[x] < g[y]; });
        key[static_cast<std::size_t>(a)].resize(o.size());
        for (std::size_t i = 0; i < o.size(); ++i) key[static_cast<std::size_t>(a)][i] = g[o[i]];
      });
    }
  };
  int A_ = 0, pairs_ = 0;
  std::vector<char> pair_;
  std::array<Side, 2> side_;
};

// One shape's vectors towards the anchors and, as queries, their anchor weights (DenseOptions::
// anchor_weight_power, with the shortcut masks). `all`: every vertex's at once. Otherwise (geodesic
// vectors, whose rows are each their own vertex's) rows are filled in as the matching asks for them,
// the same numbers as the whole table's: matched at its 50 samples (the selection's flip checks),
// the dense map of a SCAPE pair reads about 2,000 of each shape's 12,500 rows, and weights 130 of the
// target's (SCAPE 003->004, the mean over its 40 such maps).
class AnchorVectors {
 public:
  AnchorVectors(const ShapeData& shape, const std::vector<int>& anchors, bool heat, bool normalise, bool weighted,
                float sigma, float power, const Shortcuts* shortcuts, int side, bool all)
      : normalise_(normalise), weighted_(weighted), sigma_(sigma), power_(power), shortcuts_(shortcuts), side_(side), all_(all) {
    if (all) {
      H_ = anchor_vectors(shape, anchors, heat, normalise);
      if (weighted) {
        W_ = anchor_weights(H_, sigma, power);
        if (shortcuts) tbb::parallel_for(0, static_cast<int>(W_.rows()), [&](int v) { mask_row(v); });
      }
      return;
    }
    if (heat) throw Error("internal: heat vectors come as whole columns (AnchorVectors needs `all`)");
    for (int a : anchors) g_.push_back(shape.row(a));
    H_.resize(shape.num_vertices(), static_cast<Eigen::Index>(anchors.size()));
    have_h_.assign(static_cast<std::size_t>(shape.num_vertices()), 0);
    if (weighted) {
      W_.resize(H_.rows(), H_.cols());
      have_w_.assign(have_h_.size(), 0);
    }
  }
  int dimension() const { return static_cast<int>(H_.cols()); }
  // Fills in the vectors of `rows` (repeats allowed) that are missing; not thread-safe.
  void require(std::span<const int> rows) {
    if (all_) return;
    const std::vector<int> missing = take_missing(rows, have_h_);
    tbb::parallel_for(std::size_t{0}, missing.size(), [&](std::size_t k) {
      const int v = missing[k];
      for (std::size_t a = 0; a < g_.size(); ++a) H_(v, static_cast<Eigen::Index>(a)) = geodesic_entry(g_[a][v]);
      if (normalise_) normalise_row(H_, v);
    });
  }
  // Fills in the weights of `rows` as queries (and their vectors).
  void require_weights(std::span<const int> rows) {
    require(rows);
    if (all_ || !weighted_) return;
    const std::vector<int> missing = take_missing(rows, have_w_);
    tbb::parallel_for(std::size_t{0}, missing.size(), [&](std::size_t k) {
      weight_row(H_, W_, missing[k], sigma_, power_);
      if (shortcuts_) mask_row(missing[k]);
    });
  }
  const float* vector(int v) const { return H_.row(v).data(); }
  const float* weights(int v) const { return W_.row(v).data(); }

 private:
  // A vertex gives the anchors the noise shortened from it no weight (the others' sum to 1 again).
  void mask_row(int v) {
    if (!shortcuts_->any(side_, v)) return;
    for (Eigen::Index d = 0; d < W_.cols(); ++d)
      if (shortcuts_->ignores(side_, v, static_cast<int>(d))) W_(v, d) = 0;
    const float sum = W_.row(v).sum();
    if (sum > 0) W_.row(v) /= sum;
  }
  static std::vector<int> take_missing(std::span<const int> rows, std::vector<char>& have) {
    std::vector<int> missing;
    for (int v : rows)
      if (!have[static_cast<std::size_t>(v)]) {
        have[static_cast<std::size_t>(v)] = 1;
        missing.push_back(v);
      }
    return missing;
  }
  bool normalise_, weighted_;
  float sigma_, power_;
  const Shortcuts* shortcuts_;
  int side_;
  bool all_;
  std::vector<const double*> g_;
  RowMatrixXf H_, W_;
  std::vector<char> have_h_, have_w_;
};

// DenseOptions::refine_anchors: each matched image moves, within a geodesic ball around it, to the
// vertex that best fits the distances to the images of the vertex's nearest anchors.
void refine_locally(const ShapeData& S, const ShapeData& T, const SparseMap& anchors, const DenseOptions& options,
                    const Shortcuts* shortcuts, std::vector<int>& map) {
  SparseMap distinct;  // the supplemented robust map repeats matches; each source once here
  std::vector<int> index;  // each distinct one's first place in `anchors`
  for (std::size_t k = 0; k < anchors.size(); ++k)
    if (std::none_of(distinct.begin(), distinct.end(), [&](const VertexMatch& d) { return d.source == anchors[k].source; })) {
      distinct.push_back(anchors[k]);
      index.push_back(static_cast<int>(k));
    }
  const int A = static_cast<int>(distinct.size());
  const int K = std::min(options.refine_anchors, A);
  if (K < 3) return;
  std::vector<const double*> as, at;
  for (const VertexMatch& m : distinct) {
    as.push_back(S.row(m.source));
    at.push_back(T.row(m.target));
  }
  const int VS = S.num_vertices();
  // The ball's vertex count grows with #V / N; capped in edge lengths, the cost stays linear in #V
  // (TOSCA michael, 52K vertices: dense stage 10 s before the refinement, 67 s uncapped).
  const double radius = std::min(options.refine_radius * T.sampling_radius, options.refine_max_edges * T.mean_edge);
  const double sigma = S.sampling_radius, power = options.anchor_weight_power;
  std::vector<int> refined(map);
  tbb::parallel_for(tbb::blocked_range<int>(0, VS, 256), [&](const tbb::blocked_range<int>& r) {
    std::vector<std::pair<double, int>> near(static_cast<std::size_t>(A));
    std::vector<double> want(static_cast<std::size_t>(K)), weight(static_cast<std::size_t>(K));
    std::vector<const double*> rows(static_cast<std::size_t>(K));
    for (int v = r.begin(); v < r.end(); ++v) {
      const int start = map[static_cast<std::size_t>(v)];
      if (start < 0) continue;
      for (int a = 0; a < A; ++a) {
        // An anchor the noise shortened from v counts as out of reach (DenseOptions::shortcut_sign).
        const bool ignored = shortcuts && shortcuts->ignores(0, v, index[static_cast<std::size_t>(a)]);
        near[static_cast<std::size_t>(a)] = {ignored ? kUnreachable : as[static_cast<std::size_t>(a)][v], a};
      }
      std::partial_sort(near.begin(), near.begin() + K, near.end());
      // Another component, or (shortcut masks) fewer than K anchors kept: the image stays.
      if (!std::isfinite(near[static_cast<std::size_t>(K - 1)].first)) continue;
      double wsum = 0;
      for (int k = 0; k < K; ++k) {
        const auto [d, a] = near[static_cast<std::size_t>(k)];
        want[static_cast<std::size_t>(k)] = d;
        weight[static_cast<std::size_t>(k)] = std::pow(sigma / (d + sigma), power);
        wsum += weight[static_cast<std::size_t>(k)];
        rows[static_cast<std::size_t>(k)] = at[static_cast<std::size_t>(a)];
      }
      const double prior = options.refine_hks_weight * wsum * T.sampling_radius / 0.1;
      const double fv = prior > 0 ? S.hks[v] : 0.0;
      auto cost = [&](int u) {
        double c = prior > 0 ? prior * std::abs(fv - T.hks[u]) : 0.0;
        for (int k = 0; k < K; ++k) {
          const double t = rows[static_cast<std::size_t>(k)][u];
          c += weight[static_cast<std::size_t>(k)] * (std::isfinite(t) ? std::abs(want[static_cast<std::size_t>(k)] - t) : 1.0);
        }
        return c;
      };
      // The image itself first, so that it stays on ties.
      double best = cost(start);
      int arg = start;
      for (int u : geodesic_ball(T.graph, start, radius)) {
        const double c = cost(u);
        if (c < best) {
          best = c;
          arg = u;
        }
      }
      refined[static_cast<std::size_t>(v)] = arg;
    }
  });
  map = std::move(refined);
}

}  // namespace

DenseResult dense_map(const ShapeData& S, const ShapeData& T, const SparseMap& anchors,
                      const SparseMap& triplet, const DenseOptions& options, std::span<const int> only,
                      const SparseMap& refinement_anchors) {
  const int VS = S.num_vertices(), VT = T.num_vertices();
  if (S.hks.size() != VS || T.hks.size() != VT || triplet.size() != 3)
    throw Error("internal: dense_map needs both shapes' heat times set (ShapeData::set_heat_times) and a triplet");
  std::vector<int> anchor_s, anchor_t;
  for (const VertexMatch& m : anchors) {
    anchor_s.push_back(m.source);
    anchor_t.push_back(m.target);
  }
  const bool raw = options.descriptor == DenseDescriptor::AnchorDistances;
  const bool heat = options.descriptor == DenseDescriptor::Heat;
  const float keep = static_cast<float>(options.trim_keep);
  std::unique_ptr<Shortcuts> shortcuts;
  if (raw && options.shortcut_sign != 0 && keep >= 1) shortcuts = std::make_unique<Shortcuts>(S, T, anchor_s, anchor_t, options);
  const bool weighted = raw && (options.anchor_weight_power > 0 || shortcuts) && keep >= 1;
  // With `only`, geodesic vectors are filled in as they are read (AnchorVectors); heat vectors and the
  // full map take every vertex's.
  const bool lazy = !only.empty() && !heat;
  const float sigma = static_cast<float>(S.sampling_radius), power = static_cast<float>(options.anchor_weight_power);
  AnchorVectors HS(S, anchor_s, heat, !raw, weighted, sigma, power, shortcuts.get(), 0, !lazy);
  AnchorVectors HT(T, anchor_t, heat, !raw, weighted, sigma, power, shortcuts.get(), 1, !lazy);
  const int D = HS.dimension();
  // Query vertex v of S against w of T, or (backward) w of T against v of S; the query's weights.
  auto forward = [&](int v, int w, float bound) {
    if (weighted) return weighted_l1(HS.vector(v), HT.vector(w), HS.weights(v), D);
    return raw ? trimmed_l1(HS.vector(v), HT.vector(w), D, keep) : linf(HS.vector(v), HT.vector(w), D, bound);
  };
  auto backward = [&](int w, int v, float bound) {
    if (weighted) return weighted_l1(HT.vector(w), HS.vector(v), HT.weights(w), D);
    return raw ? trimmed_l1(HT.vector(w), HS.vector(v), D, keep) : linf(HT.vector(w), HS.vector(v), D, bound);
  };

  const std::array<int, 3> ta{triplet[0].source, triplet[1].source, triplet[2].source};
  const std::array<int, 3> tb{triplet[0].target, triplet[1].target, triplet[2].target};
  const TripletIndex index_t(T, tb, !raw), index_s(S, ta, !raw);
  const FilterOptions& f = options.filter;
  const double slack = f.ratio_slack_edges * T.mean_edge;
  const double rho = f.reodesic_filter ? f.rho : 0.0;  // rho = 0 accepts every finite distance
  const double big = std::numeric_limits<double>::max() / 4;
  const double slack_or_all = f.reodesic_filter ? slack : big;
  auto hks_ok = [&](int s, int t) { return !f.hks_filter || std::abs(S.hks[s] - T.hks[t]) <= f.hks_tolerance; };

  // Candidate generation: the ratio box of Eq. (11) over all vertices, or (AnchorDistances) the nearest
  // neighbours in anchor-distance space, then the same filters.
  std::unique_ptr<AnchorSpaceIndex> space_s, space_t;
  if (raw) {
    space_s = std::make_unique<AnchorSpaceIndex>(S, anchor_s);
    space_t = std::make_unique<AnchorSpaceIndex>(T, anchor_t);
  }
  // Candidates on the other shape of query vertex q (indices of the query's shape first); `hks` is
  // called as hks(q, candidate).
  auto candidates = [&](int shape_q, const TripletIndex& index_q, const TripletIndex& index_o, const AnchorSpaceIndex* space_q,
                        const AnchorSpaceIndex* space_o, int q, auto&& hks, std::vector<int>& out) {
    if (!raw) {
      index_o.candidates(index_q.coords(q), rho, slack_or_all, [&](int c) { return hks(q, c); }, out);
      return;
    }
    if (shortcuts && shortcuts->any(shape_q, q)) {
      // Its distances to the anchors the noise shortened would mislead the nearest neighbours in
      // anchor-distance space: the candidates are the vertices whose distances to the images of q's
      // three nearest anchors it keeps agree with q's within a tolerance (twice as wide if none).
      const ShapeData& Q = shape_q == 0 ? S : T;
      const ShapeData& O = shape_q == 0 ? T : S;
      const std::vector<int>& aq = shape_q == 0 ? anchor_s : anchor_t;
      const std::vector<int>& ao = shape_q == 0 ? anchor_t : anchor_s;
      const auto& near = shortcuts->near(shape_q, q);
      out.clear();
      if (near[0] < 0) return;
      std::array<double, 3> want{};
      for (int k = 0; k < 3; ++k)
        if (near[static_cast<std::size_t>(k)] >= 0) want[static_cast<std::size_t>(k)] = Q.row(aq[static_cast<std::size_t>(near[static_cast<std::size_t>(k)])])[q];
      const auto coords = index_q.coords(q);
      for (double widen = 1; widen <= 2 && out.empty(); widen *= 2) {
        auto tol = [&](double d) { return widen * (0.5 * O.sampling_radius + options.shortcut_relative * d); };
        const std::vector<double>& key = shortcuts->key(1 - shape_q, near[0]);
        const std::vector<int>& order = shortcuts->order(1 - shape_q, near[0]);
        const double lo = want[0] - tol(want[0]), hi = want[0] + tol(want[0]);
        for (auto it = std::lower_bound(key.begin(), key.end(), lo); it != key.end() && *it <= hi; ++it) {
          const int c = order[static_cast<std::size_t>(it - key.begin())];
          bool fits = true;
          for (int k = 1; k < 3 && fits; ++k) {
            const int a = near[static_cast<std::size_t>(k)];
            if (a >= 0) fits = std::abs(O.row(ao[static_cast<std::size_t>(a)])[c] - want[static_cast<std::size_t>(k)]) <= tol(want[static_cast<std::size_t>(k)]);
          }
          if (fits && hks(q, c) && index_o.compatible(coords, c, rho, slack_or_all)) out.push_back(c);
        }
      }
      std::sort(out.begin(), out.end());
      return;
    }
    // Where the filters leave none of the nearest neighbours, four times as many are asked for, up to
    // options.widen_rounds times (not in the paper): on the TOSCA dog 2455 vertices had no candidate
    // among 48 and 1361 among 200 (NOTES.md section 26).
    const auto coords = index_q.coords(q);
    for (int k = options.neighbours, round = 0;; k *= 4, ++round) {
      space_o->nearest(space_q->point(q), k, out);
      std::erase_if(out, [&](int c) { return !hks(q, c) || !index_o.compatible(coords, c, rho, slack_or_all); });
      if (!out.empty() || round >= options.widen_rounds || k >= space_o->size()) break;
    }
  };
  auto candidates_in_t = [&](int v, std::vector<int>& out) {
    candidates(0, index_s, index_t, space_s.get(), space_t.get(), v, hks_ok, out);
  };
  auto candidates_in_s = [&](int w, std::vector<int>& out) {
    candidates(1, index_t, index_s, space_t.get(), space_s.get(), w, [&](int q, int c) { return hks_ok(c, q); }, out);
  };

  // The source vertices to match: all, or only `only`.
  std::vector<int> sources(only.begin(), only.end());
  if (only.empty()) {
    sources.resize(static_cast<std::size_t>(VS));
    std::iota(sources.begin(), sources.end(), 0);
  }
  const int NS = static_cast<int>(sources.size());

  // Backward, for the consistency test: the back matches v' of the targets `ws` (each once), each by
  // the same rule as the forward match. The paper's v' is simply the source vertex with the closest
  // vector to w (Section 4.8). The filters only narrow that choice: where they leave w no source vertex
  // at all (TOSCA dog: 1585 of the 1617 inconsistent vertices, whose matches were as good as the rest),
  // v' is the nearest unfiltered one, so that the test still asks whether w leads back to v.
  std::vector<int> back(static_cast<std::size_t>(VT), -1);
  auto back_matches = [&](const std::vector<int>& ws) {
    constexpr std::size_t kChunk = 8192;  // candidate lists held at a time
    std::vector<std::vector<int>> cand;
    for (std::size_t first = 0; first < ws.size(); first += kChunk) {
      const std::size_t n = std::min(kChunk, ws.size() - first);
      cand.assign(n, {});
      tbb::parallel_for(std::size_t{0}, n, [&](std::size_t k) {
        const int w = ws[first + k];
        candidates_in_s(w, cand[k]);
        if (cand[k].empty() && raw && options.unfiltered_back_match) space_s->nearest(space_t->point(w), options.neighbours, cand[k]);
      });
      if (lazy) {
        std::vector<int> rows;
        for (const std::vector<int>& c : cand) rows.insert(rows.end(), c.begin(), c.end());
        HS.require(rows);
        HT.require_weights(std::span<const int>(ws).subspan(first, n));
      }
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t k = r.begin(); k < r.end(); ++k) {
          const int w = ws[first + k];
          float best = std::numeric_limits<float>::infinity();
          for (int v : cand[k]) {
            const float d = backward(w, v, best);
            if (d < best) {
              best = d;
              back[static_cast<std::size_t>(w)] = v;
            }
          }
        }
      });
    }
  };

  // Forward, with the consistency filter: the nearest heat vector whose backward match returns within
  // zeta of the vertex (Section 4.8), trying candidates in order of heat-vector distance.
  const double zeta = options.zeta_fraction * S.max_geodesic;
  auto consistent = [&](int v, int w) {
    const int v_back = back[static_cast<std::size_t>(w)];
    // Eqs. (12)-(13). The estimate is biased: g(v, v) comes out as the weighted distance to v's
    // three samples (up to a sampling radius, which can exceed zeta on a coarse sampling), so
    // the bias g(v, v) is subtracted. Not in the paper.
    return v_back >= 0 && (*S.barycentric)(v, v_back) - (*S.barycentric)(v, v) <= zeta;
  };
  DenseResult out;
  out.map.assign(static_cast<std::size_t>(VS), -1);
  std::vector<char> reason(static_cast<std::size_t>(VS), 0);  // 1 no candidate, 2 inconsistent
  std::vector<int> counts(static_cast<std::size_t>(VS), 0);
  using Ranked = std::vector<std::pair<float, int>>;  // candidates by vector distance, nearest first
  auto rank = [&](int v, const std::vector<int>& cand, Ranked& ranked) {
    counts[static_cast<std::size_t>(v)] = static_cast<int>(cand.size());
    ranked.clear();
    for (int w : cand) ranked.push_back({forward(v, w, std::numeric_limits<float>::infinity()), w});
    std::sort(ranked.begin(), ranked.end());
    if (ranked.empty()) reason[static_cast<std::size_t>(v)] = 1;
  };
  // A source none of whose candidates passes the test: unmatched, or with --complete the nearest.
  auto inconsistent = [&](int v, const Ranked& ranked) {
    reason[static_cast<std::size_t>(v)] = 2;
    if (options.complete) out.map[static_cast<std::size_t>(v)] = ranked.front().second;
  };
  if (!lazy) {
    // Every target's back match that the test may ask for: all, or with `only` those of the sources'
    // candidates.
    std::vector<int> targets;
    if (only.empty()) {
      targets.resize(static_cast<std::size_t>(VT));
      std::iota(targets.begin(), targets.end(), 0);
    } else if (options.consistency_filter) {
      std::vector<int> cand;
      for (int v : sources) {
        candidates_in_t(v, cand);
        targets.insert(targets.end(), cand.begin(), cand.end());
      }
      std::sort(targets.begin(), targets.end());
      targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
    }
    if (options.consistency_filter) back_matches(targets);
    tbb::parallel_for(tbb::blocked_range<int>(0, NS, 64), [&](const tbb::blocked_range<int>& r) {
      std::vector<int> cand;
      Ranked ranked;
      for (int k = r.begin(); k < r.end(); ++k) {
        const int v = sources[static_cast<std::size_t>(k)];
        candidates_in_t(v, cand);
        rank(v, cand, ranked);
        if (ranked.empty()) continue;
        if (!options.consistency_filter) {
          out.map[static_cast<std::size_t>(v)] = ranked.front().second;
          continue;
        }
        const auto it = std::find_if(ranked.begin(), ranked.end(), [&](const auto& c) { return consistent(v, c.second); });
        if (it != ranked.end()) out.map[static_cast<std::size_t>(v)] = it->second;
        else inconsistent(v, ranked);
      }
    });
  } else {
    // A few sources (`only`): their candidates and vectors first, then the back matches in rounds, each
    // undecided source's next candidate at a time, so that only the back matches the test asks for are
    // computed (most sources take their first candidate). The same map as the whole table's.
    std::vector<std::vector<int>> cand(static_cast<std::size_t>(NS));
    tbb::parallel_for(0, NS, [&](int k) { candidates_in_t(sources[static_cast<std::size_t>(k)], cand[static_cast<std::size_t>(k)]); });
    std::vector<int> rows;
    for (const std::vector<int>& c : cand) rows.insert(rows.end(), c.begin(), c.end());
    HS.require_weights(sources);
    HT.require(rows);
    std::vector<Ranked> ranked(static_cast<std::size_t>(NS));
    tbb::parallel_for(0, NS, [&](int k) {
      rank(sources[static_cast<std::size_t>(k)], cand[static_cast<std::size_t>(k)], ranked[static_cast<std::size_t>(k)]);
    });
    std::vector<int> undecided;
    for (int k = 0; k < NS; ++k) {
      const Ranked& rk = ranked[static_cast<std::size_t>(k)];
      if (rk.empty()) continue;
      if (options.consistency_filter) undecided.push_back(k);
      else out.map[static_cast<std::size_t>(sources[static_cast<std::size_t>(k)])] = rk.front().second;
    }
    std::vector<std::size_t> next(static_cast<std::size_t>(NS), 0);  // the candidate each source tries
    std::vector<char> asked(static_cast<std::size_t>(VT), 0);
    while (!undecided.empty()) {
      std::vector<int> ws;
      for (int k : undecided)
        if (const int w = ranked[static_cast<std::size_t>(k)][next[static_cast<std::size_t>(k)]].second; !asked[static_cast<std::size_t>(w)]) {
          asked[static_cast<std::size_t>(w)] = 1;
          ws.push_back(w);
        }
      back_matches(ws);
      std::vector<int> still;
      for (int k : undecided) {
        const int v = sources[static_cast<std::size_t>(k)];
        const Ranked& rk = ranked[static_cast<std::size_t>(k)];
        std::size_t& at = next[static_cast<std::size_t>(k)];
        if (consistent(v, rk[at].second)) out.map[static_cast<std::size_t>(v)] = rk[at].second;
        else if (++at < rk.size()) still.push_back(k);
        else inconsistent(v, rk);
      }
      undecided = std::move(still);
    }
  }

  // --complete: vertices with no filtered candidate at all take the nearest heat vector anywhere: with
  // AnchorDistances among the nearest neighbours in anchor-distance space, unfiltered (O(log V), not
  // O(V)), else over every target.
  if (options.complete) {
    std::vector<int> open;
    for (int v : sources)
      if (out.map[static_cast<std::size_t>(v)] < 0) open.push_back(v);
    std::vector<std::vector<int>> near(open.size());
    if (raw)
      tbb::parallel_for(std::size_t{0}, open.size(), [&](std::size_t k) { space_t->nearest(space_s->point(open[k]), options.neighbours, near[k]); });
    std::vector<int> every;
    if (!raw) {
      every.resize(static_cast<std::size_t>(VT));
      std::iota(every.begin(), every.end(), 0);
    }
    if (lazy && raw)
      for (const std::vector<int>& n : near) HT.require(n);
    else if (lazy)
      HT.require(every);
    tbb::parallel_for(std::size_t{0}, open.size(), [&](std::size_t k) {
      float best = std::numeric_limits<float>::infinity();
      int arg = 0;
      for (int w : raw ? near[k] : every) {
        const float d = forward(open[k], w, best);
        if (d < best) {
          best = d;
          arg = w;
        }
      }
      out.map[static_cast<std::size_t>(open[k])] = arg;
    });
  }
  if (options.refine_anchors > 0 && only.empty()) {
    if (refinement_anchors.empty()) refine_locally(S, T, anchors, options, shortcuts.get(), out.map);
    else refine_locally(S, T, refinement_anchors, options, nullptr, out.map);
  }

  double total = 0;
  for (int v : sources) {
    total += counts[static_cast<std::size_t>(v)];
    out.no_candidate += reason[static_cast<std::size_t>(v)] == 1;
    out.inconsistent += reason[static_cast<std::size_t>(v)] == 2;
    out.unmatched += out.map[static_cast<std::size_t>(v)] < 0;
  }
  out.unmatched += VS - NS;  // vertices left out by `only`
  out.mean_candidates = NS > 0 ? total / NS : 0;
  if (shortcuts) {
    out.shortcut_pairs = shortcuts->pairs();
    for (int v : sources) out.shortcut_vertices += shortcuts->any(0, v);
  }
  return out;
}

}  // namespace reodesic
