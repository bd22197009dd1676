// The sparse map of Section 4.6 on its own: a shape against a rigidly moved copy of itself, with the
// true triplet, comes back exact (every augmented path's heat vectors equal its own image's, so each
// source path votes for itself), with and without the ratio filter (the path taken where the topology
// differs); a wrong triplet gives a worse map and a higher D_iso.
#include <gtest/gtest.h>

#include "reodesic/core/simd.h"
#include "reodesic/match/shape_data.h"
#include "reodesic/match/sparse_map.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

struct CopyPair {
  ShapeData S, T;
  CopyPair() : S(test::spiky_sphere(4), {}), T(test::rigidly_moved(test::spiky_sphere(4)), {}) {
    const std::vector<double> times = default_heat_times(S.spectrum);
    S.set_heat_times(times);
    T.set_heat_times(times);
  }
};

// Source samples (by row) matched to the same vertex on the copy.
SparseMap same_vertices(const ShapeData& S, std::initializer_list<int> rows) {
  SparseMap m;
  for (int r : rows) m.push_back({S.sample_vertex(r), S.sample_vertex(r), 0.0});
  return m;
}

int exact_matches(const SparseResult& r) {
  int exact = 0;
  for (const VertexMatch& m : r.map) exact += m.source == m.target;
  return exact;
}

TEST(SparseMap, RigidCopyWithTheTrueTripletComesBackExact) {
  CopyPair p;
  // Rigid motion keeps every edge length, so both shapes draw the same samples.
  for (int r = 0; r < p.S.num_samples(); ++r) ASSERT_EQ(p.T.sample_vertex(r), p.S.sample_vertex(r));
  const SparseOptions options;
  const SamplePaths PS(p.S, options.path_vertices), PT(p.T, options.path_vertices);
  for (const bool ratio_filter : {true, false}) {
    SCOPED_TRACE(ratio_filter ? "ratio filter on" : "ratio filter off");
    SparseOptions o = options;
    o.filter.reodesic_filter = ratio_filter;
    const SparseResult r = sparse_map_from_triplet(p.S, p.T, PS, PT, same_vertices(p.S, {0, 1, 2}), o);
    EXPECT_GE(static_cast<int>(r.map.size()), p.S.num_samples() * 9 / 10);
    EXPECT_EQ(exact_matches(r), static_cast<int>(r.map.size()));
    EXPECT_LT(r.distortion, 1e-9);
    // Every vote is a sum of 1 - delta with delta = 0 for the path's own image: a whole number.
    for (const VertexMatch& m : r.map) EXPECT_NEAR(m.vote, std::round(m.vote), 1e-4);
  }
}

// The L_inf of the path comparison has an AVX2 form (where the CPU has it) beside the SSE2 and scalar
// ones: the same maximum, so the same votes and the same map bit for bit, on a stretched copy without
// the ratio filter (where the most paths are compared).
TEST(SparseMap, TheVectorFormsOfTheComparisonVoteAlike) {
  if (!avx2_enabled()) GTEST_SKIP() << "this CPU has no AVX2: only the SSE2 and scalar forms run";
  ShapeData S(test::spiky_sphere(4), {}), T(test::stretched_along_x(test::spiky_sphere(4), 1.3), {});
  const std::vector<double> times = default_heat_times(S.spectrum);
  S.set_heat_times(times);
  T.set_heat_times(times);
  SparseOptions o;
  o.filter.reodesic_filter = false;
  const SamplePaths PS(S, o.path_vertices), PT(T, o.path_vertices);
  SparseMap triplet;
  for (int r = 0; r < 3; ++r) triplet.push_back({S.sample_vertex(r), T.sample_vertex(r), 0.0});
  const SparseResult wide = sparse_map_from_triplet(S, T, PS, PT, triplet, o);
  SparseResult narrow;
  {
    const Avx2Off off;
    narrow = sparse_map_from_triplet(S, T, PS, PT, triplet, o);
  }
  ASSERT_GT(wide.map.size(), 10u);
  ASSERT_EQ(wide.map.size(), narrow.map.size());
  for (std::size_t k = 0; k < wide.map.size(); ++k) {
    EXPECT_EQ(wide.map[k].source, narrow.map[k].source);
    EXPECT_EQ(wide.map[k].target, narrow.map[k].target);
    EXPECT_EQ(wide.map[k].vote, narrow.map[k].vote);
  }
  EXPECT_EQ(wide.distortion, narrow.distortion);
}

TEST(SparseMap, AWrongTripletGivesAWorseMap) {
  CopyPair p;
  const SparseOptions options;
  const SamplePaths PS(p.S, options.path_vertices), PT(p.T, options.path_vertices);
  const SparseResult right = sparse_map_from_triplet(p.S, p.T, PS, PT, same_vertices(p.S, {0, 1, 2}), options);
  // The two longest spikes' tips swapped: no isometry maps the spiky sphere that way.
  SparseMap wrong = same_vertices(p.S, {0, 1, 2});
  std::swap(wrong[0].target, wrong[1].target);
  const SparseResult bad = sparse_map_from_triplet(p.S, p.T, PS, PT, wrong, options);
  EXPECT_LT(exact_matches(bad), exact_matches(right) / 2);
  EXPECT_GT(bad.distortion, 100 * right.distortion + 1e-6);
}

}  // namespace
}  // namespace reodesic
