// Polishing the samples' images (polish.h): on an exactly isometric pair the images return to the
// truth from a rough start, and the distortion they report is that of the truth.
#include <gtest/gtest.h>

#include "reodesic/match/polish.h"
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

// A vertex `hops` edges away from v along the first neighbours.
int walk(const EdgeGraph& g, int v, int hops) {
  for (int h = 0; h < hops; ++h) v = g.neighbors[static_cast<std::size_t>(g.offsets[static_cast<std::size_t>(v)])];
  return v;
}

TEST(Polish, RoughStartReturnsToTheTruthOnAnIsometricCopy) {
  const Mesh m = test::spiky_sphere(4);
  ShapeData S(m, {}), T(moved_copy(m), {});
  // Start: the first 12 samples, each image pushed 3 edges off its true vertex (the vertex ids agree).
  SparseMap start;
  for (int r = 0; r < 12; ++r) start.push_back({S.sample_vertex(r), walk(T.graph, S.sample_vertex(r), 3), 0});
  std::vector<int> targets;
  for (const VertexMatch& x : start) targets.push_back(x.target);
  T.ensure_rows(targets);
  const PolishResult p = polish_samples(S, T, start, {});
  ASSERT_EQ(static_cast<int>(p.map.size()), S.num_samples());
  int exact = 0;
  for (const VertexMatch& x : p.map) exact += x.source == x.target;
  EXPECT_EQ(exact, S.num_samples());
  EXPECT_LT(p.distortion, 1e-6);
  for (const VertexMatch& x : p.map) EXPECT_NO_THROW(T.row(x.target));  // rows left for the dense map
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

}  // namespace
}  // namespace reodesic
