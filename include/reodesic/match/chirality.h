#pragma once
// Chirality: on which side of a few anchors a vertex lies, intrinsically. At a vertex v the directions
// towards three anchors (the negative gradients of their geodesic distance fields, in the tangent
// plane) have a cyclic order about the surface normal. An orientation-preserving isometry keeps that
// order and a reflection reverses it. A body's extremities (hands, feet, head) lie near its
// front-back plane of symmetry, so a triplet of extremities fixes a map only up to that reflection:
// distances, heat kernels and the filters of Section 4.8 agree with both. Chirality tells the two
// apart. Not in the paper (NOTES.md section 19).
//
// One triplet alone is fragile: where two anchors lie in nearly the same direction the order means
// nothing, and near an anchor's cut locus its direction jumps. So a signature takes every triplet of
// K anchors (the extremities of a brute-force map: C(5,3) = 10) and two signatures are compared by
// their normalised dot product.
#include <span>
#include <vector>

#include "reodesic/match/correspondence.h"
#include "reodesic/match/shape_data.h"

namespace reodesic {

// Signed areas, one per triplet (i < j < k in lexicographic order) of the anchors whose distance rows
// (#V values each) are `fields`: twice the area of the triangle of the unit directions from v towards
// anchors i, j, k, divided by its largest value 3 sqrt(3)/2, so within [-1, 1]; positive when they
// turn counter-clockwise about the normal. The gradients are least-squares fits over the two-ring of
// v in its tangent plane. A gradient shorter than `min_gradient` (a ridge of the distance field: the
// cut locus, or the anchor itself) zeroes every triplet that uses it.
std::vector<double> chirality_signature(const ShapeData& shape, std::span<const double* const> fields, int v,
                                        double min_gradient = 0.7);

// Agreement of two signatures: sum a_k b_k / sum |a_k b_k| in [-1, 1] (0 when nothing is shared),
// and the shared weight sum |a_k b_k| (how much the value can be trusted).
struct ChiralityAgreement {
  double agreement = 0;
  double weight = 0;
};
ChiralityAgreement chirality_agreement(std::span<const double> a, std::span<const double> b);


// Seeds for the orientation-keeping twin of a reflected map: the triplet itself, and every source
// sample whose chirality towards the triplet is trusted (magnitude >= min_magnitude) matched to the
// target vertex of the same trusted side whose distances to the triplet's targets are closest (L1).
// Leaves distance rows on T for every seed's target. The distances to three
// anchors alone cannot tell a point from its mirror image; the side can.
SparseMap chirality_seeds(const ShapeData& S, ShapeData& T, const SparseMap& triplet, double min_magnitude = 0.2);

}  // namespace reodesic
