// Consistent, outward face winding (orient.h): the normals of the flip check follow it.
#include "reodesic/geometry/orient.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

// Share of faces whose normal points away from the origin (the shapes here are star-shaped about it).
double outward_share(const Mesh& m) {
  int out = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    out += (b - a).cross(c - a).dot((a + b + c) / 3.0) > 0;
  }
  return static_cast<double>(out) / m.num_faces();
}

Mesh reversed(Mesh m) {
  for (int f = 0; f < m.num_faces(); ++f) std::swap(m.F(f, 1), m.F(f, 2));
  return m;
}

TEST(OrientOutward, LeavesAnOutwardMeshAsItIs) {
  const Mesh m = icosphere(3);
  ASSERT_EQ(outward_share(m), 1.0);
  Mesh copy = m;
  const OrientStats s = orient_outward(copy);
  EXPECT_EQ(s.flipped_faces, 0);
  EXPECT_EQ(s.patches, 1);
  EXPECT_EQ(s.conflicts, 0);
  EXPECT_EQ(copy.F, m.F);
}

TEST(OrientOutward, ReversedMeshIsTurnedBack) {
  const Mesh m = icosphere(3);
  Mesh r = reversed(m);
  EXPECT_EQ(outward_share(r), 0.0);
  EXPECT_EQ(orient_outward(r).flipped_faces, m.num_faces());
  EXPECT_EQ(outward_share(r), 1.0);
  EXPECT_EQ(r.V, m.V);  // vertices untouched
}

TEST(OrientOutward, RandomlyFlippedFacesAreMadeConsistentAndOutward) {
  const Mesh m = icosphere(4);
  for (const bool start_reversed : {false, true}) {
    Mesh x = start_reversed ? reversed(m) : m;
    std::mt19937 rng(7);
    int flipped = 0;
    for (int f = 0; f < x.num_faces(); ++f)
      if (rng() % 3 == 0) {
        std::swap(x.F(f, 1), x.F(f, 2));
        ++flipped;
      }
    ASSERT_GT(flipped, x.num_faces() / 4);
    const OrientStats s = orient_outward(x);
    EXPECT_EQ(outward_share(x), 1.0) << start_reversed;
    EXPECT_EQ(s.conflicts, 0);
    EXPECT_EQ(s.flipped_faces, start_reversed ? x.num_faces() - flipped : flipped);
    // The same triangles as before, each with its corners in one of its two cyclic orders.
    for (int f = 0; f < x.num_faces(); ++f) {
      Eigen::Vector3i a = x.F.row(f), b = m.F.row(f);
      std::sort(a.data(), a.data() + 3);
      std::sort(b.data(), b.data() + 3);
      EXPECT_EQ(a, b);
    }
  }
}

TEST(OrientOutward, OpenSheetFacesOneWayAndAMoebiusBandIsReported) {
  // A flat grid: consistent, whichever side.
  Mesh g = grid(8, 6, 1.0);
  std::mt19937 rng(3);
  for (int f = 0; f < g.num_faces(); ++f)
    if (rng() % 2) std::swap(g.F(f, 1), g.F(f, 2));
  orient_outward(g);
  int up = 0;
  for (int f = 0; f < g.num_faces(); ++f) {
    const Eigen::Vector3d a = g.V.row(g.F(f, 0)), b = g.V.row(g.F(f, 1)), c = g.V.row(g.F(f, 2));
    up += (b - a).cross(c - a).z() > 0;
  }
  EXPECT_TRUE(up == 0 || up == g.num_faces()) << up;

  // A Moebius band: no consistent winding exists; the search says so and returns.
  const int n = 24;
  Mesh band;
  band.V.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    for (int s = 0; s < 2; ++s) {
      const double w = s ? 0.3 : -0.3;
      const double r = 1 + w * std::cos(t / 2);
      band.V.row(2 * i + s) << r * std::cos(t), r * std::sin(t), w * std::sin(t / 2);
    }
  }
  band.F.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    // The last strip joins the first with its two sides swapped: the half twist.
    const int c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    band.F.row(2 * i) << a, b, d;
    band.F.row(2 * i + 1) << a, d, c;
  }
  const OrientStats s = orient_outward(band);
  EXPECT_GT(s.conflicts, 0);
  EXPECT_EQ(s.patches, 1);
}

}  // namespace
}  // namespace reodesic
