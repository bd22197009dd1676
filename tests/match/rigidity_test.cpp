// Extremity rigidity (rigidity.h): an extremity's region fits, as a rigid body, where a rigidly moved
// copy of it lies, and does not fit onto its own mirror image when it is chiral.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace reodesic
