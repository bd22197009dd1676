#pragma once
// Procedural shapes for tests and the embedded demo: nothing from ../shared/data goes into the repo.
#include <utility>
#include <vector>

#include "reodesic/core/mesh.h"

namespace reodesic {

// Unit-radius icosphere, `subdivisions` Loop-style midpoint refinements of an icosahedron projected to
// the sphere (10 * 4^s + 2 vertices).
Mesh icosphere(int subdivisions);

// Flat n by m grid of unit spacing in the z = 0 plane, split into right triangles alternately.
Mesh grid(int nx, int ny, double spacing = 1.0);

struct FigureOptions {
  int resolution = 2;        // controls vertex count (about 3K vertices at 2)
  double pose = 0.0;         // 0 = rest pose; 1 = the second pose (limbs bent at shoulders, hips, knees, elbows)
  bool tunnel = false;       // join the two hands? No: a tube joining the left wrist and left hip
};

// A procedural articulated figure (torso, head, four limbs) whose vertex i is the same body point in
// every pose: the correspondence between two poses is the identity. With tunnel = true, extra
// vertices are appended (originals keep their indices) forming a shortcut tube between two limbs.
Mesh articulated_figure(const FigureOptions& options = {});

}  // namespace reodesic
