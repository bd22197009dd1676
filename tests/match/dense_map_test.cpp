// The dense map's local refinement (DenseOptions::refine_anchors): with the true anchors on the
// figure's two poses (the truth is the identity), it moves each image at most refine_radius sampling
// radii, keeps an exact map exact, and brings the map closer to the truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/match/dense_map.h"
#include "reodesic/match/polish.h"
#include "reodesic/match/shape_data.h"
#include "reodesic/shapes/procedural.h"
#include "reodesic/spectral/spectrum.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

// The samples mapped to themselves, and the first three of them as the triplet.
struct TrueAnchors {
  SparseMap anchors, triplet;
};
TrueAnchors true_anchors(ShapeData& S, ShapeData& T) {
  const std::vector<double> times = default_heat_times(S.spectrum);
  S.set_heat_times(times);
  T.set_heat_times(times);
  TrueAnchors a;
  std::vector<int> targets;
  for (int r = 0; r < S.num_samples(); ++r) {
    a.anchors.push_back({S.sample_vertex(r), S.sample_vertex(r), 0.0});
    targets.push_back(S.sample_vertex(r));
  }
  a.triplet.assign(a.anchors.begin(), a.anchors.begin() + 3);
  T.ensure_rows(targets);
  return a;
}

// The figure's rest pose (source) against its bent pose (target), with the true anchors.
FigureOptions bent_pose() {
  FigureOptions o;
  o.pose = 1.0;
  return o;
}
struct BentFigure {
  ShapeData S{articulated_figure(FigureOptions{}), {}}, T{articulated_figure(bent_pose()), {}};
  TrueAnchors t = true_anchors(S, T);
};

// Filters strict enough that on the bent figure some vertices have no candidate and some fail the
// consistency test (a tight HKS tolerance; with session 19's band of 0.5 no vertex fails the test
// here), and no local refinement, so that the choices themselves are compared.
DenseOptions strict_filters() {
  DenseOptions o;
  o.filter.hks_tolerance = 0.01;
  o.filter.rho = 0.8;
  o.refine_anchors = 0;
  return o;
}

// Mean Euclidean distance (in mean edge lengths of T) between each matched image and the vertex itself.
double mean_error(const ShapeData& T, const std::vector<int>& map) {
  double sum = 0;
  int n = 0;
  for (int v = 0; v < static_cast<int>(map.size()); ++v)
    if (map[static_cast<std::size_t>(v)] >= 0) {
      sum += (T.mesh.V.row(map[static_cast<std::size_t>(v)]) - T.mesh.V.row(v)).norm();
      ++n;
    }
  return n ? sum / n / T.mean_edge : 0.0;
}

// On a rigidly moved copy with the true anchors, nine in ten vertices are matched and 97 % of those
// exactly (the truth is the identity).
void expect_exact_on_a_rigid_copy(const DenseOptions& options) {
  const Mesh a = test::spiky_sphere(4);
  ShapeData S(a, {}), T(test::rigidly_moved(a), {});
  const TrueAnchors t = true_anchors(S, T);
  const DenseResult r = dense_map(S, T, t.anchors, t.triplet, options);
  int exact = 0, matched = 0;
  for (int v = 0; v < S.num_vertices(); ++v)
    if (r.map[static_cast<std::size_t>(v)] >= 0) {
      ++matched;
      exact += r.map[static_cast<std::size_t>(v)] == v;
    }
  EXPECT_GT(matched, S.num_vertices() * 9 / 10);
  EXPECT_GT(exact, matched * 97 / 100);
}

TEST(DenseMap, LocalRefinementKeepsAnExactMapExact) {
  DenseOptions options;
  ASSERT_GT(options.refine_anchors, 0);
  expect_exact_on_a_rigid_copy(options);
}

TEST(DenseMap, LocalRefinementMovesImagesLittleAndTowardsTheTruth) {
  BentFigure f;
  ShapeData &S = f.S, &T = f.T;
  const TrueAnchors& t = f.t;
  DenseOptions off, on;
  off.refine_anchors = 0;
  const DenseResult before = dense_map(S, T, t.anchors, t.triplet, off);
  const DenseResult after = dense_map(S, T, t.anchors, t.triplet, on);
  EXPECT_EQ(before.unmatched, after.unmatched);  // it moves images, it does not match or unmatch
  const double radius = on.refine_radius * T.sampling_radius;
  int moved = 0;
  for (int v = 0; v < S.num_vertices(); v += 37) {  // every 37th vertex: one Dijkstra each
    const int b = before.map[static_cast<std::size_t>(v)], c = after.map[static_cast<std::size_t>(v)];
    ASSERT_EQ(b < 0, c < 0);
    if (b < 0 || b == c) continue;
    ++moved;
    EXPECT_LE(dijkstra(T.graph, b)[static_cast<std::size_t>(c)], radius * (1 + 1e-9));
  }
  EXPECT_GT(moved, 0);
  EXPECT_LT(mean_error(T, after.map), mean_error(T, before.map));
}

// Fine anchors (the matcher's stage 5g): refined against the nearest of 200 true anchors instead of the
// 50 samples, the bent pose's map comes closer to the truth, and the same vertices are matched.
TEST(DenseMap, LocalRefinementAgainstFineAnchorsComesCloserToTheTruth) {
  BentFigure f;
  ShapeData &S = f.S, &T = f.T;
  const TrueAnchors& t = f.t;
  SparseMap fine;
  std::vector<int> targets;
  for (int v : farthest_points_beyond_samples(S, 200)) {
    fine.push_back({v, v, 0.0});
    targets.push_back(v);
  }
  T.ensure_rows(targets);
  const DenseOptions options;
  const DenseResult coarse = dense_map(S, T, t.anchors, t.triplet, options);
  const DenseResult refined = dense_map(S, T, t.anchors, t.triplet, options, {}, fine);
  EXPECT_EQ(coarse.unmatched, refined.unmatched);
  EXPECT_LT(mean_error(T, refined.map), 0.8 * mean_error(T, coarse.map));
}

// The HKS prior in the refinement (DenseOptions::refine_hks_weight): on a rigidly moved copy every
// HKS agrees at the truth, so the prior keeps an exact map exact.
TEST(DenseMap, HksPriorKeepsAnExactMapExact) {
  DenseOptions options;
  options.refine_hks_weight = 0.2;
  expect_exact_on_a_rigid_copy(options);
}

// The prior's pull: on a copy stretched by a fifth along x every HKS changes, and with the prior the
// refined images agree better in HKS with their vertices than without it (the same filters and
// candidates, so the same vertices are matched).
TEST(DenseMap, HksPriorMovesImagesTowardsAgreeingHks) {
  const Mesh a = test::spiky_sphere(4);
  ShapeData S(a, {}), T(test::stretched_along_x(a), {});
  const TrueAnchors t = true_anchors(S, T);
  DenseOptions off, on;
  on.refine_hks_weight = 0.4;
  const DenseResult plain = dense_map(S, T, t.anchors, t.triplet, off);
  const DenseResult held = dense_map(S, T, t.anchors, t.triplet, on);
  EXPECT_EQ(plain.unmatched, held.unmatched);
  auto hks_gap = [&](const std::vector<int>& map) {
    double sum = 0;
    int n = 0;
    for (int v = 0; v < S.num_vertices(); ++v)
      if (const int u = map[static_cast<std::size_t>(v)]; u >= 0) {
        sum += std::abs(S.hks[v] - T.hks[u]);
        ++n;
      }
    return sum / n;
  };
  EXPECT_LT(hks_gap(held.map), 0.8 * hks_gap(plain.map));
}

// Where the filters leave a vertex nothing (a tight HKS tolerance on a bent pose), the two ways of
// filling in: wider candidate searches, and back matches that are unfiltered. Neither unmatches a
// vertex: a vertex's candidates, where it has some, are unchanged, and so is every back match that
// exists, so the first candidate that passed the consistency test still passes (an earlier one may
// now pass too, and then wins). What they add or change is near the truth (the identity).
TEST(DenseMap, WiderCandidatesAndUnfilteredBackMatchesOnlyAddMatches) {
  BentFigure f;
  ShapeData &S = f.S, &T = f.T;
  const TrueAnchors& t = f.t;
  DenseOptions strict = strict_filters();
  strict.widen_rounds = 0;
  strict.unfiltered_back_match = false;
  DenseOptions back = strict, wide = strict;
  back.unfiltered_back_match = true;
  wide.widen_rounds = 2;
  const DenseResult r0 = dense_map(S, T, t.anchors, t.triplet, strict);
  const DenseResult rb = dense_map(S, T, t.anchors, t.triplet, back);
  const DenseResult rw = dense_map(S, T, t.anchors, t.triplet, wide);
  ASSERT_GT(r0.inconsistent, 0);
  ASSERT_GT(r0.no_candidate, 0);
  EXPECT_LT(rb.inconsistent, r0.inconsistent);
  EXPECT_EQ(rb.no_candidate, r0.no_candidate);  // the forward candidates are the same
  EXPECT_LT(rw.no_candidate, r0.no_candidate);
  for (const DenseResult* r : {&rb, &rw}) {
    std::vector<int> changed(r->map.size(), -1);
    int added = 0;
    for (std::size_t v = 0; v < changed.size(); ++v) {
      if (r0.map[v] >= 0) {
        ASSERT_GE(r->map[v], 0) << v;
      } else if (r->map[v] >= 0) {
        ++added;
      }
      if (r->map[v] != r0.map[v]) changed[v] = r->map[v];
    }
    EXPECT_GT(added, 0);
    EXPECT_LT(mean_error(T, changed), 3.0);
  }
}

// The dense map at a few source vertices (`only`, the selection's flip checks) fills in only the
// vectors it reads and computes back matches only for the candidates the consistency test tries: each
// of those vertices gets the same match as in the map of every vertex, with every descriptor, with the
// unfiltered back matches and with --complete. The strict filters leave some of them without a
// candidate and some inconsistent (every candidate tried).
TEST(DenseMap, AtAFewVerticesTheSameAsTheWholeMap) {
  BentFigure f;
  ShapeData &S = f.S, &T = f.T;
  const TrueAnchors& t = f.t;
  std::vector<DenseOptions> variants(5, strict_filters());  // (the refinement runs on whole maps only)
  variants[1].unfiltered_back_match = true;
  variants[2].complete = true;
  variants[3].descriptor = DenseDescriptor::GeodesicVector;
  variants[4].descriptor = DenseDescriptor::Heat;
  std::vector<int> few;
  for (int v = 0; v < S.num_vertices(); v += 7) few.push_back(v);
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const DenseResult all = dense_map(S, T, t.anchors, t.triplet, variants[k]);
    const DenseResult some = dense_map(S, T, t.anchors, t.triplet, variants[k], few);
    int unmatched = 0;
    for (int v : few) {
      ASSERT_EQ(some.map[static_cast<std::size_t>(v)], all.map[static_cast<std::size_t>(v)]) << "variant " << k << ", vertex " << v;
      unmatched += some.map[static_cast<std::size_t>(v)] < 0;
    }
    EXPECT_EQ(some.unmatched, unmatched + S.num_vertices() - static_cast<int>(few.size())) << "variant " << k;
    if (variants[k].complete) EXPECT_EQ(unmatched, 0);
    else EXPECT_EQ(some.no_candidate + some.inconsistent, unmatched) << "variant " << k;
    if (k == 0) {
      EXPECT_GT(some.no_candidate, 0);
      EXPECT_GT(some.inconsistent, 0);
    }
  }
}

// Shortcut masks (DenseOptions::shortcut_sign) on a pair without topological noise: no anchor pair is
// shortened by a quarter plus a sampling radius, so no vertex ignores an anchor and the map is the
// default's, vertex for vertex.
TEST(DenseMap, ShortcutMasksChangeNothingWithoutShortenedPairs) {
  BentFigure f;
  ShapeData &S = f.S, &T = f.T;
  const TrueAnchors& t = f.t;
  DenseOptions plain, masked;
  masked.shortcut_sign = +1;
  const DenseResult a = dense_map(S, T, t.anchors, t.triplet, plain), b = dense_map(S, T, t.anchors, t.triplet, masked);
  EXPECT_EQ(b.shortcut_pairs, 0);
  EXPECT_EQ(b.shortcut_vertices, 0);
  EXPECT_EQ(a.map, b.map);
}

// On the figure with a tunnel (hand to hip) against the bent figure, with the true anchors: the
// anchor pairs across the tunnel are found shortened, the vertices near them ignore those anchors,
// and the map comes closer to the truth (the identity on the original vertices).
TEST(DenseMap, ShortcutMasksBringTheTunnelledFigureCloser) {
  const test::TunnelledFigure f = test::tunnelled_figure();
  ShapeData S(f.tunnel, {}), T(f.bent, {});
  const std::vector<double> times = default_heat_times(S.spectrum);
  S.set_heat_times(times);
  T.set_heat_times(times);
  const SparseMap anchors = f.truth_at_samples(S);
  std::vector<int> targets;
  for (const VertexMatch& m : anchors) targets.push_back(m.target);
  const SparseMap triplet(anchors.begin(), anchors.begin() + 3);
  T.ensure_rows(targets);
  DenseOptions plain, masked;
  plain.filter.reodesic_filter = masked.filter.reodesic_filter = false;  // as the matcher has it under noise
  masked.shortcut_sign = +1;
  const DenseResult a = dense_map(S, T, anchors, triplet, plain), b = dense_map(S, T, anchors, triplet, masked);
  // Errors over the original vertices only (the tube's have no truth).
  const int V = f.bent.num_vertices();
  auto error = [&](const DenseResult& r) {
    std::vector<int> m(r.map.begin(), r.map.begin() + V);
    for (int v = 0; v < V; ++v)
      if (!f.original(v)) m[static_cast<std::size_t>(v)] = -1;
    return mean_error(T, m);
  };
  auto unmatched = [&](const DenseResult& r) {
    int n = 0;
    for (int v = 0; v < V; ++v) n += f.original(v) && r.map[static_cast<std::size_t>(v)] < 0;
    return n;
  };
  EXPECT_GT(b.shortcut_pairs, 0);
  EXPECT_GT(b.shortcut_vertices, 0);
  EXPECT_LT(error(b), 0.2 * error(a));  // 0.69 -> 0.07 edges
  // Round the tunnel's mouths the tube changes the HKS, and the filter rejects the true vertex; with
  // the far anchors ignored, no wrong one fits there either: 45 -> 280 of 5362 unmatched.
  EXPECT_LT(unmatched(b), V / 15);
}

}  // namespace
}  // namespace reodesic
