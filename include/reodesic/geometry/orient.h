#pragma once
// Consistent, outward face winding. The matcher's flip check (orientation agreement) and the reflected
// twins (chirality) read the surface normal from the face winding, so a target written with the opposite
// winding convention would make the right map look like a mirror image: SCAPE 000->001 gave D_grd 10.0
// instead of 1.74 with the target's faces reversed (NOTES.md section 28). Not in the paper.
#include "reodesic/core/mesh.h"

namespace reodesic {

struct OrientStats {
  int patches = 0;         // edge-connected face patches (across edges with exactly two faces)
  int flipped_faces = 0;   // faces whose winding was reversed
  int conflicts = 0;       // edges a patch crosses with the same direction twice (a Moebius-like band)
};

// Reverses faces so that every patch of faces joined by manifold edges (exactly two faces) is wound
// consistently (a shared edge runs in opposite directions in its two faces), then reverses a whole patch
// if its signed volume (about the mesh's centroid) is negative, so that normals point outward on closed
// and nearly closed surfaces. Vertex order and positions are unchanged; a consistently outward mesh is
// left as it is. A non-orientable patch keeps the first winding the search gives each face.
OrientStats orient_outward(Mesh& mesh);

}  // namespace reodesic
