// Coincident vertices joined (weld.h): a seam is no cut for geodesics.
#include "reodesic/geometry/weld.h"

#include <gtest/gtest.h>

#include "../match/test_shapes.h"
#include "reodesic/check/mesh_info.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

TEST(WeldCoincident, MeshWithoutCoincidentVerticesIsKept) {
  const Mesh m = icosphere(3);
  const WeldedMesh w = weld_coincident(m);
  EXPECT_EQ(w.merged, 0);
  EXPECT_EQ(w.dropped_faces, 0);
  EXPECT_EQ(w.mesh.V, m.V);
  EXPECT_EQ(w.mesh.F, m.F);
  for (int v = 0; v < m.num_vertices(); ++v) {
    EXPECT_EQ(w.to_welded[static_cast<std::size_t>(v)], v);
    EXPECT_EQ(w.representative[static_cast<std::size_t>(v)], v);
  }
}

TEST(WeldCoincident, SeamIsClosedAgain) {
  const Mesh m = icosphere(3);
  const Mesh cut = test::with_seam(m);
  ASSERT_GT(cut.num_vertices(), m.num_vertices() + 5);
  EXPECT_GT(mesh_info(cut).boundary_edges, 0);  // the seam is a cut
  const WeldedMesh w = weld_coincident(cut);
  EXPECT_EQ(w.merged, cut.num_vertices() - m.num_vertices());
  EXPECT_EQ(w.mesh.V, m.V);  // the copies come last, so the first occurrences are the original
  EXPECT_EQ(w.mesh.F, m.F);
  for (int v = m.num_vertices(); v < cut.num_vertices(); ++v) {
    const int o = w.to_welded[static_cast<std::size_t>(v)];
    EXPECT_EQ(cut.V.row(v), m.V.row(o));
    EXPECT_EQ(w.representative[static_cast<std::size_t>(o)], o);
  }
  EXPECT_EQ(mesh_info(w.mesh).boundary_edges, 0);
}

TEST(WeldCoincident, DuplicatesInsideTheSurfaceStay) {
  // An unused copy of a vertex, and a closed surface whose vertex 0 has a twin that a second, separate
  // sphere uses: no boundary, so nothing is joined (joining would change the topology).
  Mesh m = icosphere(2);
  const int n = m.num_vertices();
  Mesh extra = m;
  extra.V.conservativeResize(n + 1, 3);
  extra.V.row(n) = m.V.row(0);
  EXPECT_EQ(weld_coincident(extra).merged, 0);
  Mesh two;
  two.V.resize(2 * n, 3);
  two.V << m.V, m.V;
  two.F.resize(2 * m.num_faces(), 3);
  two.F << m.F, (m.F.array() + n).matrix();
  const WeldedMesh w = weld_coincident(two);
  EXPECT_EQ(w.merged, 0);
  EXPECT_EQ(w.mesh.F, two.F);
}

TEST(WeldCoincident, FaceWithTwoCoincidentCornersIsDropped) {
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0;  // vertex 3 repeats vertex 1
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 1, 4, 3, 3, 4, 2;  // the second face collapses (1 and 3 are one point)
  const WeldedMesh w = weld_coincident(m);
  EXPECT_EQ(w.merged, 1);
  EXPECT_EQ(w.dropped_faces, 1);
  EXPECT_EQ(w.mesh.num_vertices(), 4);
  EXPECT_EQ(w.mesh.num_faces(), 2);
  EXPECT_EQ(w.to_welded[3], 1);
  EXPECT_EQ(w.to_welded[4], 3);
}

}  // namespace
}  // namespace reodesic
