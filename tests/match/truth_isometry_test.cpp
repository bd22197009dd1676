// The truth-isometry diagnosis (truth_isometry.h): on an isometric pair the truth has no distortion,
// a wrong map has, and the mirror image of a symmetric shape is exactly as isometric as the truth.
#include <gtest/gtest.h>

#include "reodesic/core/errors.h"
#include "reodesic/match/truth_isometry.h"
#include "test_shapes.h"

namespace reodesic {
namespace {

std::vector<std::pair<int, int>> identity_truth(int n) {
  std::vector<std::pair<int, int>> t;
  for (int i = 0; i < n; ++i) t.emplace_back(i, i);
  return t;
}

std::vector<int> identity_map(int n) {
  std::vector<int> m(static_cast<std::size_t>(n));
  std::iota(m.begin(), m.end(), 0);
  return m;
}

// Per vertex, the vertex nearest to its mirror image through the plane x = 0.
std::vector<int> mirror_map(const Mesh& m) {
  std::vector<int> out(static_cast<std::size_t>(m.num_vertices()));
  for (int v = 0; v < m.num_vertices(); ++v) {
    Eigen::RowVector3d p = m.V.row(v);
    p.x() = -p.x();
    Eigen::Index best;
    (m.V.rowwise() - p).rowwise().squaredNorm().minCoeff(&best);
    out[static_cast<std::size_t>(v)] = static_cast<int>(best);
  }
  return out;
}

TEST(TruthIsometry, TheTruthOfARigidCopyHasNoDistortionAndAWrongMapHas) {
  const Mesh a = test::spiky_sphere(4), b = test::rigidly_moved(a);
  const int n = a.num_vertices();
  const TruthIsometry right = truth_isometry(a, b, identity_map(n), identity_truth(n));
  EXPECT_EQ(right.samples, 50);
  EXPECT_LT(right.truth_seeded, 1e-6);
  EXPECT_LT(right.truth_polished, 1e-6);
  EXPECT_LT(right.truth_polish_drift, 1e-6);
  EXPECT_NEAR(right.map_polished, right.truth_polished, 1e-9);

  // The spiky sphere has no symmetry: its mirror image moves the spikes, so distances disagree.
  const TruthIsometry wrong = truth_isometry(a, b, mirror_map(a), identity_truth(n));
  EXPECT_LT(wrong.truth_polished, 1e-6);
  EXPECT_GT(wrong.map_seeded, 1.0);    // mean edge lengths
  EXPECT_GT(wrong.map_polished, 0.5);  // polishing cannot make a wrong map agree
}

TEST(TruthIsometry, TheMirrorImageOfASymmetricShapeIsAsIsometricAsTheTruth) {
  Mesh a = icosphere(4);  // an ellipsoid: symmetric through x = 0, the icosphere's vertices too
  a.V.col(1) *= 0.7;
  a.V.col(2) *= 0.45;
  const Mesh b = test::rigidly_moved(a);
  const int n = a.num_vertices();
  const TruthIsometry t = truth_isometry(a, b, mirror_map(a), identity_truth(n));
  EXPECT_LT(t.truth_seeded, 1e-6);
  EXPECT_LT(t.map_seeded, 1e-6);  // the diagnosis cannot tell them apart, and says so
  EXPECT_LT(t.map_polished, 1e-6);
}

TEST(TruthIsometry, BadArgumentsAreClearErrors) {
  const Mesh a = test::spiky_sphere(3);
  const int n = a.num_vertices();
  EXPECT_THROW(truth_isometry(a, a, std::vector<int>(static_cast<std::size_t>(n - 1), 0), identity_truth(n)), InvalidInputError);
  EXPECT_THROW(truth_isometry(a, a, identity_map(n), {{0, n}}), InvalidInputError);              // target out of range
  EXPECT_THROW(truth_isometry(a, a, std::vector<int>(static_cast<std::size_t>(n), -1), identity_truth(n)),
               InvalidInputError);                                                                // nothing mapped
}

}  // namespace
}  // namespace reodesic
