// Extremity rigidity (rigidity.h): an extremity's region fits, as a rigid body, where a rigidly moved
// copy of it lies, and does not fit onto its own mirror image when it is chiral.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "reodesic/match/rigidity.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

// The matcher's spiky sphere with twisted elliptic horns for spikes: each tip region is chiral, like a
// hand, so its mirror image fits onto it by no rotation.
Mesh twisted_horns() { return test::spiky_sphere(4, 0.5); }

Mesh mirrored(const Mesh& m) {
  Mesh out = m;
  out.V.col(0) *= -1;               // a reflection ...
  out.F.col(1).swap(out.F.col(2));  // ... re-wound so that the normals stay outward
  return out;
}

TEST(Rigidity, ARigidCopyFitsAndAMirrorImageDoesNot) {
  const Mesh m = twisted_horns();
  const ShapeData S(m, {}), T(test::rigidly_moved(m), {}), R(mirrored(m), {});
  ExtremityRigidity onto_copy(S, T, 5), onto_mirror(S, R, 5);
  for (int e = 0; e < 5; ++e) {
    const int tip = S.sample_vertex(e);  // vertex ids are shared: the tip's image is the same vertex
    const double copy = onto_copy.residual(e, tip), mirror = onto_mirror.residual(e, tip);
    EXPECT_LT(copy, 0.05) << "extremity " << e;
    EXPECT_GT(mirror, 0.15) << "extremity " << e;
    EXPECT_GT(mirror, 4 * copy + 0.1) << "extremity " << e;
  }
}

TEST(Rigidity, ScoreIsTheMeanOverTheExtremitiesAndPlacesMatter) {
  const Mesh m = twisted_horns();
  const ShapeData S(m, {}), T(test::rigidly_moved(m), {});
  ExtremityRigidity rigidity(S, T, 5);
  SparseMap right, swapped;
  for (int e = 0; e < S.num_samples(); ++e) {
    const int v = S.sample_vertex(e);
    right.push_back({v, v, 0});
  }
  swapped = right;
  std::swap(swapped[0].target, swapped[1].target);  // the two longest spikes' tips exchanged
  double mean = 0;
  for (int e = 0; e < 5; ++e) mean += rigidity.residual(e, S.sample_vertex(e)) / 5;
  EXPECT_DOUBLE_EQ(rigidity.score(right), mean);
  EXPECT_LT(rigidity.score(right), 0.05);
  // A tip placed on another spike's tip: the spikes differ in length, so its region does not fit.
  EXPECT_GT(rigidity.score(swapped), rigidity.score(right) + 0.1);
  EXPECT_EQ(rigidity.score({}), 0.0);
}

TEST(Rigidity, CachedResidualsAreTheComputedOnes) {
  const Mesh m = twisted_horns();
  const ShapeData S(m, {}), T(test::rigidly_moved(m), {});
  ExtremityRigidity a(S, T, 5), b(S, T, 5);
  const int t = S.sample_vertex(2);
  const double first = a.residual(2, t);
  EXPECT_EQ(a.residual(2, t), first);
  EXPECT_EQ(b.residual(2, t), first);  // deterministic: the same starts, the same iterations
}

// ICP slides only a few edges, so a tip placed off its true image fits worse than it should (TOPKIDS
// kid09: 0.08 edges within 6 edges of the image, 0.5-0.67 from 8 on; on these horns 0 within 1-2.5
// edges, 0.34-0.72 at 3). With the snap the tip is also placed at the target's nearest AGD maximum: with
// the extremities at AGD maxima (the matcher's rule) a rigid copy fits from half a sampling radius down
// the horn, and a mirror image still fits from nowhere.
TEST(Rigidity, ATipPlacedOffItsImageSnapsToTheTargetsMaximum) {
  const Mesh m = twisted_horns();
  ShapeOptions agd;
  agd.extremity_rule = ExtremityRule::AgdMaxima;
  const ShapeData S(m, agd), T(test::rigidly_moved(m), agd), R(mirrored(m), agd);
  RigidityOptions at_image, better_fit;
  at_image.snap_radius = 0;
  better_fit.snap_share = 1;  // the better of the two fits
  ExtremityRigidity snapped(S, T, 5, better_fit), unsnapped(S, T, 5, at_image), onto_mirror(S, R, 5, better_fit),
      by_default(S, T, 5);
  double gain = 0;
  for (int e = 0; e < 5; ++e) {
    const int tip = S.sample_vertex(e);
    const double* g = S.row(tip);
    int off = tip;  // the vertex nearest half a sampling radius from the tip, down its horn
    for (int v = 0; v < S.num_vertices(); ++v)
      if (std::abs(g[v] - 0.5 * S.sampling_radius) < std::abs(g[off] - 0.5 * S.sampling_radius)) off = v;
    ASSERT_NE(off, tip);
    EXPECT_EQ(snapped.snap(off), tip) << "extremity " << e;  // vertex ids are shared with the copy
    EXPECT_EQ(unsnapped.snap(off), off);
    const double from_off = snapped.residual(e, off), at_off = unsnapped.residual(e, off);
    EXPECT_LT(from_off, 0.05) << "extremity " << e;
    const double at_tip = unsnapped.residual(e, tip);
    EXPECT_NEAR(from_off, std::min(at_off, at_tip), 1e-12);
    // By default a share of the snap's gain counts.
    const double share = RigidityOptions{}.snap_share;
    EXPECT_NEAR(by_default.residual(e, off), at_off - share * std::max(0.0, at_off - at_tip), 1e-12);
    EXPECT_GT(onto_mirror.residual(e, off), 0.15) << "extremity " << e;
    gain += (at_off - from_off) / 5;
  }
  EXPECT_GT(gain, 0.2);  // placed off the tip, the region alone mostly misses its fit
}

}  // namespace
}  // namespace reodesic
