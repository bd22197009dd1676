// The dense map's local refinement (DenseOptions::refine_anchors): with the true anchors on the
// figure's two poses (the truth is the identity), it moves each image at most refine_radius sampling
// radii, keeps an exact map exact, and brings the map closer to the truth.
#include <gtest/gtest.h>

#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/match/dense_map.h"
#include "reodesic/match/shape_data.h"
#include "reodesic/shapes/procedural.h"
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

TEST(DenseMap, LocalRefinementKeepsAnExactMapExact) {
  const Mesh a = test::spiky_sphere(4);
  ShapeData S(a, {}), T(test::rigidly_moved(a), {});
  const TrueAnchors t = true_anchors(S, T);
  DenseOptions options;
  ASSERT_GT(options.refine_anchors, 0);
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

TEST(DenseMap, LocalRefinementMovesImagesLittleAndTowardsTheTruth) {
  FigureOptions rest, bent;
  bent.pose = 1.0;
  ShapeData S(articulated_figure(rest), {}), T(articulated_figure(bent), {});
  const TrueAnchors t = true_anchors(S, T);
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

// Where the filters leave a vertex nothing (a tight HKS tolerance on a bent pose), the two ways of
// filling in: wider candidate searches, and back matches that are unfiltered. Neither unmatches a
// vertex: a vertex's candidates, where it has some, are unchanged, and so is every back match that
// exists, so the first candidate that passed the consistency test still passes (an earlier one may
// now pass too, and then wins). What they add or change is near the truth (the identity).
TEST(DenseMap, WiderCandidatesAndUnfilteredBackMatchesOnlyAddMatches) {
  FigureOptions rest, bent;
  bent.pose = 1.0;
  ShapeData S(articulated_figure(rest), {}), T(articulated_figure(bent), {});
  const TrueAnchors t = true_anchors(S, T);
  DenseOptions strict;
  strict.filter.hks_tolerance = 0.01;
  strict.widen_rounds = 0;
  strict.unfiltered_back_match = false;
  strict.refine_anchors = 0;  // compare the choices themselves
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

}  // namespace
}  // namespace reodesic
