// Polishing the samples' images (polish.h): on an exactly isometric pair the images return to the
// truth from a rough start, and the distortion they report is that of the truth.
#include <gtest/gtest.h>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "reodesic/core/simd.h"
#include "reodesic/match/polish.h"
#include "reodesic/spectral/spectrum.h"
#include "reodesic/shapes/procedural.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

// A rigidly moved copy: every distance agrees at the identity, so it is the polishing optimum.
Mesh moved_copy(const Mesh& m) {
  Mesh out = m;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  out.V = (m.V * R.transpose()).rowwise() + Eigen::RowVector3d(0.3, -2.0, 5.0);
  return out;
}

// Both shapes' HKS at the default heat times, and the identity at S's samples (T is a moved copy).
SparseMap with_hks_and_truth(ShapeData& S, ShapeData& T) {
  const std::vector<double> times = default_heat_times(S.spectrum);
  S.set_heat_times(times);
  T.set_heat_times(times);
  SparseMap truth;
  for (int r = 0; r < S.num_samples(); ++r) truth.push_back({S.sample_vertex(r), S.sample_vertex(r), 0});
  return truth;
}

// A vertex `hops` edges away from v along the first neighbours.
int walk(const EdgeGraph& g, int v, int hops) {
  for (int h = 0; h < hops; ++h) v = g.neighbors[static_cast<std::size_t>(g.offsets[static_cast<std::size_t>(v)])];
  return v;
}

// A rough start: the first 12 samples, each image pushed 3 edges off the vertex of the same id (the
// truth on a moved copy), with T's rows at those images.
SparseMap rough_start(const ShapeData& S, ShapeData& T) {
  SparseMap start;
  std::vector<int> targets;
  for (int r = 0; r < 12; ++r) {
    start.push_back({S.sample_vertex(r), walk(T.graph, S.sample_vertex(r), 3), 0});
    targets.push_back(start.back().target);
  }
  T.ensure_rows(targets);
  return start;
}

TEST(Polish, RoughStartReturnsToTheTruthOnAnIsometricCopy) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(moved_copy(m), {});
  const SparseMap start = rough_start(S, T);
  const PolishResult p = polish_samples(S, T, start, {});
  ASSERT_EQ(static_cast<int>(p.map.size()), S.num_samples());
  int exact = 0;
  for (const VertexMatch& x : p.map) exact += x.source == x.target;
  EXPECT_EQ(exact, S.num_samples());
  EXPECT_LT(p.distortion, 1e-6);
  for (const VertexMatch& x : p.map) EXPECT_NO_THROW(T.row(x.target));  // rows left for the dense map
}

// The polishing's search has an AVX2 form (where the CPU has it), an SSE2 and a scalar one, and starts
// bounded by each image's current place; all must choose the same images bit for bit. On a stretched
// copy (not isometric, so the images settle off the identity), with the HKS prior and the fold guard.
TEST(Polish, TheSearchsVectorFormsChooseTheSameImages) {
  if (!avx2_enabled()) GTEST_SKIP() << "this CPU has no AVX2: only the SSE2 and scalar forms run";
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(test::stretched_along_x(m, 1.3), {});
  with_hks_and_truth(S, T);
  const SparseMap start = rough_start(S, T);
  PolishOptions options;
  options.hks_weight = 0.5;
  options.fold_guard = true;
  const PolishResult wide = polish_samples(S, T, start, options);
  PolishResult narrow;
  {
    const Avx2Off off;
    ASSERT_FALSE(avx2_enabled());
    narrow = polish_samples(S, T, start, options);
  }
  EXPECT_TRUE(avx2_enabled());
  ASSERT_EQ(wide.map.size(), narrow.map.size());
  int moved = 0;
  for (std::size_t k = 0; k < wide.map.size(); ++k) {
    EXPECT_EQ(wide.map[k].target, narrow.map[k].target) << "sample " << k;
    moved += wide.map[k].target != wide.map[k].source;
  }
  EXPECT_GT(moved, 0);  // the stretch moved images: the search had real choices to make
  EXPECT_EQ(wide.objective, narrow.objective);
  EXPECT_EQ(wide.distortion, narrow.distortion);
  EXPECT_EQ(wide.sweeps, narrow.sweeps);
}

// The HKS prior (PolishOptions::hks_weight) costs nothing at the truth of a rigidly moved copy (the
// HKS agree there), so the images still return to it exactly from a rough start.
TEST(Polish, HksPriorKeepsTheTruthOfAnIsometricCopy) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(moved_copy(m), {});
  with_hks_and_truth(S, T);
  const SparseMap start = rough_start(S, T);
  PolishOptions o;
  o.hks_weight = 0.4;
  const PolishResult p = polish_samples(S, T, start, o);
  for (const VertexMatch& x : p.map) EXPECT_EQ(x.source, x.target);
  EXPECT_LT(p.distortion, 1e-6);
  EXPECT_LT(p.objective, 1e-6);
}

// The prior's pull: on a copy stretched by a fifth along x (not isometric, and every HKS changes) the
// images polished from the truth with the prior agree better in HKS than those polished without it,
// and they pay for it in distance (the distances' optimum is elsewhere). Here that moves them further
// from the truth (0.23 -> 1.07 edges): the prior is for pairs whose local shape the deformation keeps,
// such as SCAPE's articulations (NOTES.md section 48), and the matcher applies it to the winner only.
TEST(Polish, HksPriorTradesDistanceForDescriptorAgreement) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(test::stretched_along_x(m), {});
  const SparseMap truth = with_hks_and_truth(S, T);
  std::vector<int> targets;
  for (const VertexMatch& x : truth) targets.push_back(x.target);
  T.ensure_rows(targets);
  auto hks_gap = [&](const PolishResult& p) {
    double sum = 0;
    for (const VertexMatch& x : p.map) sum += std::abs(S.hks[x.source] - T.hks[x.target]);
    return sum / static_cast<double>(p.map.size());
  };
  const PolishResult plain = polish_samples(S, T, truth, {});
  PolishOptions o;
  o.hks_weight = 0.4;
  const PolishResult held = polish_samples(S, T, truth, o);
  EXPECT_LT(hks_gap(held), 0.5 * hks_gap(plain));
  EXPECT_GT(held.distortion, plain.distortion);
  EXPECT_GT(held.objective, plain.objective);  // the objective counts the prior too
}

TEST(Polish, AWrongImageIsPulledBackByTheOthers) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(moved_copy(m), {});
  // Start from the true images of all samples but send one to a far vertex (another spike's tip).
  SparseMap start;
  for (int r = 0; r < S.num_samples(); ++r) start.push_back({S.sample_vertex(r), S.sample_vertex(r), 0});
  start[7].target = S.sample_vertex(0);
  const PolishResult p = polish_samples(S, T, start, {});
  for (const VertexMatch& x : p.map) EXPECT_EQ(x.source, x.target);
  // Without sweeps the wrong start image is not corrected by itself, but the Eq. (10) first images are
  // already right: 49 true anchors outvote one wrong one in the L1 sum.
  PolishOptions none;
  none.max_sweeps = 0;
  const PolishResult q = polish_samples(S, T, start, none);
  for (const VertexMatch& x : q.map) EXPECT_EQ(x.source, x.target);
}

TEST(Polish, AWrongMapCannotBePolishedIntoAgreement) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(moved_copy(m), {});
  // The five extremities (spike tips) matched with a cyclic shift: the spikes differ in length, so no
  // placement of the other samples makes the distances agree.
  SparseMap right, wrong;
  for (int r = 0; r < 5; ++r) {
    right.push_back({S.sample_vertex(r), S.sample_vertex(r), 0});
    wrong.push_back({S.sample_vertex(r), S.sample_vertex((r + 1) % 5), 0});
  }
  const PolishResult good = polish_samples(S, T, right, {});
  const PolishResult bad = polish_samples(S, T, wrong, {});
  EXPECT_LT(good.distortion, 1e-6);
  EXPECT_GT(bad.distortion, 2 * T.mean_edge);
}

// The fold guard's count (polish.h): none at the truth; one when a sample's image is put on the
// image of a spike tip far from it, whose HKS the tip's own agrees with and the sample's does not.
TEST(Polish, FoldCountNamesAnImageOnAFarSamplesPlace) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(moved_copy(m), {});
  const SparseMap truth = with_hks_and_truth(S, T);
  PolishOptions o;
  EXPECT_EQ(fold_count(S, T, truth, o), 0);
  // The sample farthest from tip 0 whose HKS differs from the tip's by more than the rule's margin.
  const int tip = S.sample_vertex(0);
  int far = -1;
  for (int r = 1; r < S.num_samples(); ++r) {
    const int v = S.sample_vertex(r);
    if (std::abs(S.hks[v] - S.hks[tip]) > 3 * o.fold_hks_margin && (far < 0 || S.g(tip, v) > S.g(tip, S.sample_vertex(far)))) far = r;
  }
  ASSERT_GE(far, 0);
  ASSERT_GT(S.g(tip, S.sample_vertex(far)), o.fold_source_radii * S.sampling_radius);
  SparseMap folded = truth;
  folded[static_cast<std::size_t>(far)].target = tip;
  EXPECT_EQ(fold_count(S, T, folded, o), 1);
  // A guarded polish from the truth keeps it: the guard only acts where there is a fold.
  o.fold_guard = true;
  const PolishResult p = polish_samples(S, T, truth, o);
  for (const VertexMatch& x : p.map) EXPECT_EQ(x.source, x.target);
  // And from the folded start the image leaves the tip's place (the others outvote it too, so this
  // only shows the guard does not hold it there).
  const PolishResult q = polish_samples(S, T, folded, o);
  EXPECT_EQ(fold_count(S, T, q.map, o), 0);
}


// Mirror folds: two limb tips of the figure with the same HKS, one planted on the other's image. The
// HKS guard cannot tell which is wrong (fold_count 0), mirror_folds names the pair, polishing with one
// kept apart holds it apart, and undo_mirror_folds returns both to the truth. (On an exactly isometric
// copy either way back ends at the truth; which way the objective chooses is tested on the real
// centaur, Matcher.RealCentaurMirrorFoldIsUndone.)
TEST(Polish, AMirrorFoldIsNamedKeptApartAndUndone) {
  const Mesh m = articulated_figure({.resolution = 1});
  ShapeData S(m, {}), T(moved_copy(m), {});
  const SparseMap truth = with_hks_and_truth(S, T);
  PolishOptions o;
  o.fold_guard = true;
  // The pair of far samples whose HKS agree best (two limb tips).
  int a = -1, b = -1;
  double best = 1e9;
  for (int i = 0; i < S.num_samples(); ++i)
    for (int j = i + 1; j < S.num_samples(); ++j) {
      const int u = S.sample_vertex(i), v = S.sample_vertex(j);
      const double d = std::abs(S.hks[u] - S.hks[v]);
      if (S.g(u, v) > 3 * o.fold_source_radii * S.sampling_radius && d < best) best = d, a = i, b = j;
    }
  ASSERT_GE(a, 0);
  ASSERT_LT(best, o.fold_hks_margin);
  std::vector<int> sv;
  for (const VertexMatch& x : truth) sv.push_back(x.target);
  T.ensure_rows(sv);
  EXPECT_TRUE(mirror_folds(S, T, truth, o).empty());
  SparseMap folded = truth;
  folded[static_cast<std::size_t>(a)].target = S.sample_vertex(b);
  EXPECT_EQ(fold_count(S, T, folded, o), 0);  // the HKS rule does not decide it
  const auto named = mirror_folds(S, T, folded, o);
  ASSERT_EQ(named.size(), 1u);
  EXPECT_EQ(named[0], std::make_pair(a, b));
  // Kept apart, an image stays apart_radii (1.5) from the other's however the rest pull: the sample
  // nearest to a in the source must keep that far from a's image, which the truth does not.
  int c = -1;
  for (int r = 0; r < S.num_samples(); ++r)
    if (r != a && (c < 0 || S.g(S.sample_vertex(a), S.sample_vertex(r)) < S.g(S.sample_vertex(a), S.sample_vertex(c)))) c = r;
  ASSERT_LT(S.g(S.sample_vertex(a), S.sample_vertex(c)), o.apart_radii * S.sampling_radius);
  const PolishResult held = polish_samples(S, T, truth, o, nullptr, {{.leaver = c, .keeper = a}});
  const int ha = held.map[static_cast<std::size_t>(a)].target, hc = held.map[static_cast<std::size_t>(c)].target;
  T.ensure_rows(std::vector<int>{ha});
  EXPECT_GE(T.g(ha, hc), o.apart_radii * T.sampling_radius);
  EXPECT_GT(held.objective, 0);
  PolishResult p;
  p.map = folded;
  EXPECT_EQ(undo_mirror_folds(S, T, p, o, 2), 1);
  EXPECT_TRUE(mirror_folds(S, T, p.map, o).empty());
  for (const VertexMatch& x : p.map) {
    T.ensure_rows(std::vector<int>{x.target});
    EXPECT_LE(T.g(x.source, x.target), 1.01 * T.mean_edge) << "sample at " << x.source;
  }
  EXPECT_LT(p.objective, held.objective);
}

// The one-sided distortion (sided_distortion): a tunnel only shortens distances on its own shape. At
// the truth between the demo's figure with a hand-to-hip tunnel (source) and without (target), the
// side where the source's distances are the longer stays near zero, the other carries the shortcut;
// the two sides add up to twice the two-sided mean.
TEST(Polish, SidedDistortionSeparatesTheShortcutsSide) {
  const test::TunnelledFigure f = test::tunnelled_figure();
  const ShapeData S(f.tunnel, {});
  ShapeData T(f.bent, {});
  const SparseMap truth = f.truth_at_samples(S);
  ASSERT_GE(truth.size(), 40u);
  std::vector<int> targets;
  for (const VertexMatch& m : truth) targets.push_back(m.target);
  T.ensure_rows(targets);
  const double longer_on_source = sided_distortion(S, T, truth, +1), longer_on_target = sided_distortion(S, T, truth, -1);
  double both = 0;
  int pairs = 0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    for (std::size_t j = i + 1; j < truth.size(); ++j, ++pairs)
      both += std::abs(S.g(truth[i].source, truth[j].source) - T.g(truth[i].target, truth[j].target));
  EXPECT_NEAR(longer_on_source + longer_on_target, 2 * both / pairs, 1e-12);
  EXPECT_GT(longer_on_target, 5 * longer_on_source);
  EXPECT_LT(longer_on_source, 0.2 * T.mean_edge);
  // On one shape against itself both sides vanish.
  EXPECT_EQ(sided_distortion(T, T, truth, +1), 0.0);
  EXPECT_EQ(sided_distortion(T, T, truth, -1), 0.0);
}

// The shortcut cap (PolishOptions::shortcut_sign): on the figure with a tunnel against the bent figure
// (the truth is the identity on the original vertices), a pair whose distance is shorter on the noisy
// shape costs nothing at cap 0. That one-sided objective must still pin the images: from a rough start
// (every image two edges off) they return to within an edge of the truth, as with the plain one.
TEST(Polish, ShortcutCapStillReturnsARoughStartToTheTruthUnderATunnel) {
  const test::TunnelledFigure f = test::tunnelled_figure();
  const ShapeData S(f.tunnel, {});
  ShapeData T(f.bent, {});
  const SparseMap truth = f.truth_at_samples(S);
  ASSERT_GE(truth.size(), 40u);
  SparseMap rough;
  std::vector<int> targets;
  for (const VertexMatch& m : truth) {
    rough.push_back({m.source, walk(T.graph, m.target, 2), 0});
    targets.push_back(m.target);
    targets.push_back(rough.back().target);
  }
  T.ensure_rows(targets);
  // Mean Euclidean distance of the polished images from the truth, in mean edge lengths.
  auto drift = [&](const PolishResult& p) {
    double sum = 0;
    for (const VertexMatch& m : p.map) sum += (T.mesh.V.row(m.target) - T.mesh.V.row(m.source)).norm();
    return sum / static_cast<double>(p.map.size()) / T.mean_edge;
  };
  PolishOptions plain, capped;
  plain.max_sweeps = capped.max_sweeps = 60;
  capped.shortcut_sign = +1;
  capped.shortcut_cap_radii = 0;
  const PolishResult p = polish_samples(S, T, rough, plain), c = polish_samples(S, T, rough, capped);
  EXPECT_LT(drift(p), 1.0);
  EXPECT_LT(drift(c), 1.0);
  const PolishResult tp = polish_samples(S, T, truth, plain), tc = polish_samples(S, T, truth, capped);
  EXPECT_LT(tc.objective, 0.5 * tp.objective);
  // The other sign caps the pairs the bend lengthened or shortened on the target's side, not the
  // tunnel's: more stays at the truth (0.000177 against 0.000145; the plain objective 0.000567).
  PolishOptions wrong = capped;
  wrong.shortcut_sign = -1;
  EXPECT_GT(polish_samples(S, T, truth, wrong).objective, 1.1 * tc.objective);
}

// The fine anchors' points (farthest_points_beyond_samples): the samples first, then each new point
// the vertex farthest from all before it, so the spacing never grows; each point has a row on S.
TEST(Polish, FarthestPointsContinueTheSamples) {
  ShapeData S(test::spiky_sphere(4), {});
  const int total = 140;
  const std::vector<int> points = farthest_points_beyond_samples(S, total);
  ASSERT_EQ(static_cast<int>(points.size()), total);
  for (int r = 0; r < S.num_samples(); ++r) EXPECT_EQ(points[static_cast<std::size_t>(r)], S.sample_vertex(r));
  std::vector<int> sorted = points;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  double last_spacing = std::numeric_limits<double>::infinity();
  for (int k = S.num_samples(); k < total; ++k) {
    // Its distance to the nearest earlier point, and the largest such distance over all vertices.
    double spacing = std::numeric_limits<double>::infinity(), largest = 0;
    for (int v = 0; v < S.num_vertices(); ++v) {
      double nearest = std::numeric_limits<double>::infinity();
      for (int j = 0; j < k; ++j) nearest = std::min(nearest, S.g(points[static_cast<std::size_t>(j)], v));
      largest = std::max(largest, nearest);
      if (v == points[static_cast<std::size_t>(k)]) spacing = nearest;
    }
    EXPECT_DOUBLE_EQ(spacing, largest) << "point " << k;
    EXPECT_LE(spacing, last_spacing);
    last_spacing = spacing;
  }
}

// polish_points with more points than samples: from a rough start (12 samples, 3 edges off) every
// one of 140 points on a rigidly moved copy comes back to its true vertex.
TEST(Polish, PointsBeyondTheSamplesReturnToTheTruthOnAnIsometricCopy) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(moved_copy(m), {});
  const std::vector<int> points = farthest_points_beyond_samples(S, 140);
  const SparseMap start = rough_start(S, T);
  const PolishResult p = polish_points(S, T, points, start, {});
  ASSERT_EQ(p.map.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(p.map[i].source, points[i]);
    EXPECT_EQ(p.map[i].target, points[i]);
  }
  EXPECT_LT(p.distortion, 1e-6);
  // Moving the even and the odd points in turn (the matcher's fine polishing) finds the same truth.
  PolishOptions halves;
  halves.alternate_halves = true;
  halves.max_sweeps = 20;
  const PolishResult h = polish_points(S, T, points, start, halves);
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(h.map[i].target, points[i]);
  // With the samples as its points it is polish_samples.
  const PolishResult a = polish_points(S, T, S.samples.sources, start, {}), b = polish_samples(S, T, start, {});
  ASSERT_EQ(a.map.size(), b.map.size());
  for (std::size_t i = 0; i < a.map.size(); ++i) EXPECT_EQ(a.map[i].target, b.map[i].target);
  EXPECT_EQ(a.objective, b.objective);
}

}  // namespace
}  // namespace reodesic
