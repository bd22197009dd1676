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
  // Catmull-Clark levels applied to the coarse quad cage (166 quads); each final quad is then split
  // into four triangles around its centre: 1 -> 1,330 vertices, 2 -> 5,314 (default), 3 -> 21,250.
  int resolution = 2;
  // 0 = rest pose (T-pose); 1 = the second pose: limbs bent at shoulders, elbows, hips and knees, with
  // the left hand brought close to the left hip. In between, every joint angle is scaled by `pose`.
  // Joints bend smoothly over a short zone (a circular-arc bend of the limb axis), rigid elsewhere,
  // so the articulation is near-isometric: only the skin over the joints stretches or shrinks (about
  // 90 % of the edges keep their length within 10 %; FAUST's same-subject pose pairs: 77 to 94 %).
  double pose = 0.0;
  // A shortcut tube between two limbs that are close in the bent pose: the left hand and the left hip.
  // A small disc of faces is removed on each side (their vertices stay, unreferenced, so that every
  // original vertex keeps its index) and the two boundary loops are joined by a tube whose vertices
  // are appended after the originals. Genus rises from 0 to 1. The tube's connectivity is chosen in
  // the bent pose, so it is the same for every `pose`; it is short at pose 1 and long at pose 0.
  bool tunnel = false;
};

// A procedural articulated figure (torso, head, four limbs with hands and feet; about 1.75 units
// tall, standing on z = 0, facing +y, its left side towards +x) as one closed manifold triangle mesh,
// consistently oriented outwards. Vertex i is the same body point in every pose: the correspondence
// between two poses is the identity. Throws InvalidInputError for resolution outside [0, 4] or a
// non-finite pose.
Mesh articulated_figure(const FigureOptions& options = {});

// The vertices of articulated_figure(options) that some face uses (all of them without a tunnel;
// without the removed disc interiors with one), in increasing order: the source vertices of the
// identity ground truth between a tunnel variant and a clean pose.
std::vector<int> referenced_vertices(const Mesh& mesh);

}  // namespace reodesic
