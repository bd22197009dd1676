// Chirality (chirality.h): which side of three anchors a vertex lies on. A rigid motion keeps it, a
// mirror reverses it, and on a shape symmetric about the plane through its anchors it is what tells
// a point from its mirror image, which all distances to the anchors confuse.
#include <gtest/gtest.h>

#include <cmath>

#include "reodesic/match/chirality.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

Mesh mirrored(const Mesh& m) {
  Mesh out = m;
  out.V.col(0) *= -1;                  // a reflection ...
  out.F.col(1).swap(out.F.col(2));     // ... with the faces re-wound so that the normals stay outward
  return out;
}

std::vector<const double*> rows_of(ShapeData& X, const std::vector<int>& vertices) {
  X.ensure_rows(vertices);
  std::vector<const double*> rows;
  for (int v : vertices) rows.push_back(X.row(v));
  return rows;
}

TEST(Chirality, AgreementIsANormalisedDotProduct) {
  const std::vector<double> a{0.5, -0.2, 0.0}, b{0.4, -0.1, 0.9}, c{-0.4, 0.1, 0.9};
  const ChiralityAgreement same = chirality_agreement(a, b), flipped = chirality_agreement(a, c);
  EXPECT_DOUBLE_EQ(same.agreement, 1.0);
  EXPECT_DOUBLE_EQ(flipped.agreement, -1.0);
  EXPECT_DOUBLE_EQ(same.weight, 0.5 * 0.4 + 0.2 * 0.1);
  EXPECT_EQ(chirality_agreement(std::vector<double>{0, 0}, std::vector<double>{1, 1}).agreement, 0.0);
}

TEST(Chirality, RigidMotionKeepsItAndAMirrorReversesIt) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(test::rigidly_moved(m), {}), R(mirrored(m), {});
  std::vector<int> tips;  // the five spike tips: the first farthest-point samples
  for (int r = 0; r < 5; ++r) tips.push_back(S.sample_vertex(r));
  const auto fs = rows_of(S, tips), ft = rows_of(T, tips), fr = rows_of(R, tips);
  int trusted = 0, total = 0;
  for (int v = 0; v < S.num_vertices(); v += 7) {
    ++total;
    const auto a = chirality_signature(S, fs, v);
    ASSERT_EQ(a.size(), 10u);  // C(5, 3) triplets
    for (double x : a) ASSERT_LE(std::abs(x), 1.0 + 1e-9);
    const ChiralityAgreement kept = chirality_agreement(a, chirality_signature(T, ft, v));
    const ChiralityAgreement reversed = chirality_agreement(a, chirality_signature(R, fr, v));
    if (kept.weight < 0.1) continue;
    ++trusted;
    EXPECT_GT(kept.agreement, 0.999) << "vertex " << v;
    EXPECT_LT(reversed.agreement, -0.999) << "vertex " << v;
  }
  EXPECT_GT(trusted, total / 2);
}

TEST(Chirality, SeedsTellAPointFromItsMirrorImage) {
  // An ellipsoid, symmetric about z = 0, with three anchors on that plane: every point and its mirror
  // image have the same distances to all three.
  Mesh m = icosphere(4);
  m.V.col(0) *= 2.0;
  m.V.col(1) *= 1.2;
  m.V.col(2) *= 0.6;
  int east = 0, west = 0, north = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (std::abs(m.V(v, 2)) > 1e-9) continue;
    if (m.V(v, 0) > m.V(east, 0) || std::abs(m.V(east, 2)) > 1e-9) east = v;
    if (m.V(v, 0) < m.V(west, 0) || std::abs(m.V(west, 2)) > 1e-9) west = v;
    if (m.V(v, 1) > m.V(north, 1) || std::abs(m.V(north, 2)) > 1e-9) north = v;
  }
  ShapeData S(m, {}), T(test::rigidly_moved(m), {});
  const SparseMap triplet{{east, east, 0}, {west, west, 0}, {north, north, 0}};
  const SparseMap seeds = chirality_seeds(S, T, triplet, 0.2);
  int off_plane = 0;
  for (std::size_t k = 3; k < seeds.size(); ++k) {
    EXPECT_EQ(seeds[k].target, seeds[k].source) << "sample " << seeds[k].source;
    off_plane += std::abs(m.V(seeds[k].source, 2)) > 0.1;
    EXPECT_NO_THROW(T.row(seeds[k].target));  // rows left for polishing
  }
  EXPECT_GE(off_plane, 10);
}

}  // namespace
}  // namespace reodesic
