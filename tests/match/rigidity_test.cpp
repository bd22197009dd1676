// Extremity rigidity (rigidity.h): an extremity's region fits, as a rigid body, where a rigidly moved
// copy of it lies, and does not fit onto its own mirror image when it is chiral.
#include <gtest/gtest.h>

#include <cmath>

#include "reodesic/match/rigidity.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

// The spiky sphere of the matcher's tests with horns instead of round spikes: each one's cross-section
// is an ellipse that turns about the horn's axis along its length, so no plane maps a horn onto itself
// (a helix is chiral, like a hand with its thumb) and its mirror image fits onto it by no rotation.
Mesh twisted_horns() {
  Mesh m = icosphere(4);
  const Eigen::Vector3d dirs[5] = {{0, 0, 1}, {1, 0, 0.2}, {-0.3, 1, -0.1}, {-0.6, -0.7, 0.3}, {0.2, -0.3, -1}};
  const double heights[5] = {1.6, 1.2, 0.9, 0.7, 0.5};
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.V.row(v).transpose().normalized();
    double r = 1.0;
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d d = dirs[k].normalized(), u = d.unitOrthogonal(), w = d.cross(u);
      const double c = p.dot(d), azimuth = std::atan2(p.dot(w), p.dot(u));
      // Width 0.06 (in 1 - cos of the angle to the axis) stretched by half along a direction that turns
      // one radian per width down the horn.
      const double width = 0.06 * (1 + 0.5 * std::cos(2 * (azimuth - (1 - c) / 0.06)));
      r += heights[k] * std::exp(-(1.0 - c) / width);
    }
    m.V.row(v) = (r * p).transpose();
  }
  return m;
}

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
