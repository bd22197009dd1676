#pragma once
// Stage 0 (not in the paper): the noise's handles cut off before matching.
//
// A shortcut tunnel or a glued contact adds a handle, and every geodesic that passes it is shortened
// on one shape only; reodesics (Section 4.3) only route around it once robust matches exist on both
// sides. A handle can also be removed outright: cut the surface along a short loop around it (its
// meridian: a tunnel's tube, the neck of a glued contact) and close each of the two new boundary
// loops with a fan, and the shape is homeomorphic to the clean one again, with two small caps where
// the tube was (topology repair by cutting short handles: Guskov & Wood 2001, Wood et al. 2004).
//
// The loops are the shortest non-separating cycles found from many base points: for each base point
// v, the shortest-path tree T from v, then the dual spanning tree of the other edges taken greedily
// from the longest loop down (a maximum spanning tree); the edges left over close the greedy
// homology basis through v (tree-cotree, Eppstein 2003; Erickson & Whittlesey 2005), and the
// shortest of their loops is the shortest non-separating loop through v. The loop's part shared by
// the two tree paths (the stem back to v) is dropped, so the cut follows the cycle alone. Each round
// cuts the shortest cycle over all base points, removes the tube beyond each side of the cut up to
// where it meets the body (a stump left on is taken for an extremity), caps both mouths, and starts
// again on the result; a boundary loop counts as closed (a loop around a hole is not a handle).
// Cycles through a boundary vertex or a non-manifold vertex or edge are passed over. The cuts can be
// wrong where a limb is as thin as a tube; the matcher keeps them only when the spectrum agrees
// (unit_area_eigenvalues below; NOTES.md section 63).
#include <functional>
#include <memory>
#include <vector>

#include "reodesic/core/mesh.h"

namespace reodesic {

struct HandleCutOptions {
  int basepoints = 100;  // farthest-point base points: a base point within a few edges of each handle
  bool cap = true;       // close each cut's two boundary loops with a fan round a new centre vertex
  // With cap: the tube beyond each cut loop removed up to where it meets the body, the first band
  // (one mean edge wide, going out from the loop) with `stump_growth` times the loop's vertices, within
  // stump_max_edges; the cap then closes the mouth (a stump left on would be taken for an extremity).
  bool remove_stumps = true;
  double stump_growth = 2.0;
  double stump_max_edges = 60.0;
  // Loops tried per round (with a `score`, cut_handles below): the shortest loop and the next shortest
  // ones that lie elsewhere (their centroids at least candidate_apart_edges mean edges from each
  // other's), each cut in turn, and the cut with the lowest score taken. The shortest loop of a handle
  // need not be its tube: where a tunnel joins a hand to the other arm, the forearm is a loop of the
  // same handle, 10.3 edges round against the tube's 12 (SCAPE mesh004, tunnels seed 1), and cutting
  // it leaves the hand hanging from the other arm (NOTES.md section 73). The matcher tries them only
  // where the shortest loops' cuts pass its spectral test, and takes their cut only if it passes too
  // and ends no farther: SCAPE with 3 tunnels, three draws, 2.709 -> 2.336 at 4, all 35 pairs right
  // (taken whenever they pass, 2.294 at 4 and 2.99 at 3, with one pair wrong, and TOPKIDS kid01 4.90
  // -> 63.1: the glue's cuts then pass). 1: the shortest loop alone.
  int candidates = 4;
  double candidate_apart_edges = 4.0;
};

struct HandleCut {
  // The input's vertices first, at their indices and positions, then each cut's copies of its loop's
  // vertices (the far side of the cut), then the caps' centres. Faces: the input's (their corners on
  // the far side renumbered), then the caps'.
  Mesh mesh;
  // Per vertex of `mesh`: the input vertex it stands for (a copy's original, a cap centre's first loop
  // vertex); the input's vertices stand for themselves.
  std::vector<int> original;
  std::vector<double> loop_lengths;  // each cut's cycle, in the input's mean edge lengths, in cut order
};

// What one cut_handles call searched and cut, for a later call on the same mesh with the same options
// (but `candidates`) to reuse: the base points, and per round the shape searched, its cycles and the
// cuts made of them. A later round whose shape is one searched before (the same vertices and faces)
// takes that round's cycles and cuts instead of searching again, so the same answer comes sooner. The
// matcher cuts the shortest loops first and then, where it keeps their cuts, the candidates
// (HandleCutOptions::candidates): the two agree up to the first round where a candidate wins.
struct HandleCutCache {
  struct Round;  // handles.cpp
  std::vector<int> bases;
  std::vector<std::shared_ptr<Round>> rounds;
};

// Cuts up to `count` handles, one a round: the round's cut shape (cut, stumps removed, capped) is kept
// when `accept` takes it (empty: always), and the rounds stop at the first it refuses or when no cycle
// qualifies. With `score` and options.candidates > 1, each round cuts each candidate loop and keeps
// the cut shape with the lowest score (the first of equals). With `cache`, what an earlier call on the
// same mesh and options left there is reused, and this call's searches are added. Deterministic for
// any thread count, and the same with or without a cache.
HandleCut cut_handles(const Mesh& mesh, int count, const HandleCutOptions& options = {},
                      const std::function<bool(const Mesh&)>& accept = {},
                      const std::function<double(const Mesh&)>& score = {}, HandleCutCache* cache = nullptr);

// The matcher's test of the cuts (not in the paper): the Laplacian spectrum is an isometry invariant,
// so cuts that remove the noise's shortcuts bring the noisy shape's first eigenvalues (at unit area)
// near the clean shape's, and loops that cut no shortcut (a glued contact's broad patch holds several
// small handles; cutting them leaves the contact) leave them far. The first `count` eigenvalues of
// `mesh` at unit area (empty if the solve fails), and the mean |log(lambda_i / mu_i)| of two such
// (infinite if either is empty).
std::vector<double> unit_area_eigenvalues(const Mesh& mesh, int count = 10);
double spectral_distance(const std::vector<double>& lambda, const std::vector<double>& mu);

}  // namespace reodesic
