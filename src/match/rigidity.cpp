#include "reodesic/match/rigidity.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>
#include <nanoflann.hpp>
#include <tbb/parallel_for.h>

#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/sampling/farthest_point.h"

namespace reodesic {

// nanoflann over the target's vertex positions.
struct ExtremityRigidity::Tree {
  explicit Tree(const Eigen::MatrixXd& positions) : V(positions), index(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    index.buildIndex();
  }
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(V.rows()); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return V(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d)); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
  const Eigen::MatrixXd& V;
  nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Tree>, Tree, 3> index;
};

namespace {

// The 24 proper rotations of the cube: signed permutation matrices of determinant +1.
std::vector<Eigen::Matrix3d> cube_rotations() {
  std::vector<Eigen::Matrix3d> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) R(r, p[r]) = (signs >> r) & 1 ? -1.0 : 1.0;
      if (R.determinant() > 0) out.push_back(R);
    }
  return out;
}

// Rigid ICP of the points X (3 x n) onto a Tree's points (its k-d `index` over positions `V`) from
// x -> R x + shift: `iterations` updates of closest points and the best rotation and shift (Umeyama
// 1991, no scale). Returns the median closest-point distance at the end; R and shift are updated.
template <class Tree>
double icp(const Eigen::Matrix3Xd& X, const Tree& tree, int iterations, Eigen::Matrix3d& R, Eigen::Vector3d& shift) {
  const Eigen::Index n = X.cols();
  Eigen::Matrix3Xd Y(3, n);
  std::vector<double> dist(static_cast<std::size_t>(n));
  for (int it = 0; it <= iterations; ++it) {
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Vector3d y = R * X.col(k) + shift;
      std::size_t idx = 0;
      double d2 = 0;
      nanoflann::KNNResultSet<double> found(1);
      found.init(&idx, &d2);
      tree.index.findNeighbors(found, y.data(), nanoflann::SearchParams());
      Y.col(k) = tree.V.row(static_cast<Eigen::Index>(idx)).transpose();
      dist[static_cast<std::size_t>(k)] = std::sqrt(d2);
    }
    if (it == iterations) break;
    const Eigen::Matrix4d M = Eigen::umeyama(X, Y, false);
    R = M.topLeftCorner<3, 3>();
    shift = M.topRightCorner<3, 1>();
  }
  // The median: a region reaches past the wrist or ankle, which bends between poses.
  std::nth_element(dist.begin(), dist.begin() + n / 2, dist.end());
  return dist[static_cast<std::size_t>(n / 2)];
}

}  // namespace

ExtremityRigidity::ExtremityRigidity(const ShapeData& S, const ShapeData& T, int extremities,
                                     const RigidityOptions& options)
    : S_(S), T_(T), options_(options), tree_(std::make_unique<Tree>(T.mesh.V)) {
  const int M = std::min(extremities, S.num_samples());
  for (int e = 0; e < M; ++e) {
    const int tip = S.sample_vertex(e);
    const double* g = S.row(tip);
    const double radius = options.region_radii * S.sampling_radius;
    std::vector<int> region;
    for (int v = 0; v < S.num_vertices(); ++v)
      if (g[v] < radius) region.push_back(v);
    const std::size_t step = std::max<std::size_t>(1, (region.size() + static_cast<std::size_t>(options.max_points) - 1) /
                                                          static_cast<std::size_t>(std::max(1, options.max_points)));
    std::vector<int> kept;
    for (std::size_t k = 0; k < region.size(); k += step) kept.push_back(region[k]);
    Eigen::Matrix3Xd X(3, static_cast<Eigen::Index>(kept.size()));
    for (std::size_t k = 0; k < kept.size(); ++k)
      X.col(static_cast<Eigen::Index>(k)) = (S.mesh.V.row(kept[k]) - S.mesh.V.row(tip)).transpose();
    regions_.push_back(std::move(X));
    tips_.push_back(tip);
  }
  const std::vector<Eigen::Matrix3d> cube = cube_rotations();
  const Eigen::Matrix3d oblique = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (int set = 0; set < std::max(1, options.start_sets); ++set) {
    Eigen::Matrix3d twist = Eigen::Matrix3d::Identity();
    for (int k = 0; k < set; ++k) twist = oblique * twist;
    for (const Eigen::Matrix3d& R : cube) starts_.push_back(R * twist);
  }
  // Every target vertex's nearest AGD maximum, by one multi-source Dijkstra from all of them.
  snap_.resize(static_cast<std::size_t>(T.num_vertices()));
  std::iota(snap_.begin(), snap_.end(), 0);
  if (options.snap_radius > 0 && options.snap_share > 0) {
    // The maxima of the field T's extremities came from, as S's tips did; under the paper's
    // farthest-point extremities, those of the final AGD.
    const std::vector<int> maxima =
        !T.agd_maxima.empty() ? T.agd_maxima : agd_extremities(T.graph, T.agd, T.num_vertices(), T.sampling_radius);
    std::vector<int> nearest;
    const std::vector<double> d = dijkstra_from_set(T.graph, maxima, &nearest);
    for (int v = 0; v < T.num_vertices(); ++v) {
      const auto uv = static_cast<std::size_t>(v);
      if (nearest[uv] >= 0 && d[uv] <= options.snap_radius * T.sampling_radius) snap_[uv] = nearest[uv];
    }
  }
}

ExtremityRigidity::~ExtremityRigidity() = default;

double ExtremityRigidity::compute(int e, int t) const {
  const Eigen::Matrix3Xd& X = regions_[static_cast<std::size_t>(e)];
  const Eigen::Index n = X.cols();
  if (n < 3) return 0.0;
  // Coarse: every start on a subset of the region (every k-th point), a few iterations.
  const Eigen::Index step = std::max<Eigen::Index>(1, n / std::max(3, options_.coarse_points));
  Eigen::Matrix3Xd coarse(3, (n + step - 1) / step);
  for (Eigen::Index k = 0; k < coarse.cols(); ++k) coarse.col(k) = X.col(k * step);
  struct Fit {
    double median = 0;
    Eigen::Matrix3d R;
    Eigen::Vector3d shift;
  };
  std::vector<Fit> fits(starts_.size());  // each start in its own slot: the same for any thread count
  tbb::parallel_for(std::size_t{0}, starts_.size(), [&](std::size_t s) {
    Fit& f = fits[s];
    f.R = starts_[s];
    f.shift = T_.mesh.V.row(t).transpose();  // the tip (the origin of X) starts at its image
    f.median = icp(coarse, *tree_, options_.coarse_iterations, f.R, f.shift);
  });
  // Fine: the best few coarse fits go on with the whole region.
  std::vector<std::size_t> order(fits.size());
  for (std::size_t s = 0; s < order.size(); ++s) order[s] = s;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fits[a].median < fits[b].median; });
  order.resize(std::min<std::size_t>(order.size(), static_cast<std::size_t>(std::max(1, options_.fine_starts))));
  std::vector<double> fine(order.size());
  tbb::parallel_for(std::size_t{0}, order.size(), [&](std::size_t k) {
    Fit f = fits[order[k]];
    fine[k] = icp(X, *tree_, options_.iterations, f.R, f.shift);
  });
  return *std::min_element(fine.begin(), fine.end()) / T_.mean_edge;
}

int ExtremityRigidity::snap(int t) const { return snap_[static_cast<std::size_t>(t)]; }

double ExtremityRigidity::residual(int e, int t) {
  const int s = snap(t);
  const double at_image = fit(e, t);
  return s == t ? at_image : at_image - options_.snap_share * std::max(0.0, at_image - fit(e, s));
}

double ExtremityRigidity::fit(int e, int t) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = cache_.find({e, t}); it != cache_.end()) return it->second;
  }
  const double r = compute(e, t);
  std::lock_guard<std::mutex> lock(mutex_);
  cache_[{e, t}] = r;
  return r;
}

double ExtremityRigidity::score(const SparseMap& samples) {
  std::vector<std::pair<int, int>> wanted;
  for (int e = 0; e < static_cast<int>(tips_.size()); ++e)
    for (const VertexMatch& m : samples)
      if (m.source == tips_[static_cast<std::size_t>(e)] && m.target >= 0) wanted.push_back({e, m.target});
  if (wanted.empty()) return 0.0;
  std::vector<double> r(wanted.size());
  tbb::parallel_for(std::size_t{0}, wanted.size(), [&](std::size_t k) { r[k] = residual(wanted[k].first, wanted[k].second); });
  double sum = 0;
  for (double x : r) sum += x;
  return sum / static_cast<double>(r.size());
}

}  // namespace reodesic
