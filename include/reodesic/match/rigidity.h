#pragma once
// Extremity rigidity (not in the paper; NOTES.md section 40): does each extremity's region fit, as a
// rigid body, at the place a candidate map sends its tip?
//
// The selection's hardest wrong maps keep the orientation: the body turned 180 degrees about its long
// axis (the left-right flip composed with the front-back reflection). Such a map sends the left hand
// onto the right hand and the left foot onto the right foot, and at 50 samples it is often the better
// isometry (SCAPE 008->009: polished distortion 2.40 edges against 3.49 polished from the truth,
// NOTES.md section 21). But a hand or a foot is chiral, and nearly rigid between poses: the left hand
// fits onto the other shape's left hand by a rotation (a median closest-point distance of 0.2-0.4
// mean edges on SCAPE), while onto the right hand, its mirror image, no rotation fits it (0.45-0.6).
// The test needs no precise map, only the place of each tip: each region is aligned by ICP from many
// starting rotations about its tip's image, and the best alignment's residual is kept.
//
// Residuals are in the target's mean edge lengths; both shapes are at unit area (ShapeData).
#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "reodesic/match/correspondence.h"
#include "reodesic/match/shape_data.h"

namespace reodesic {

struct RigidityOptions {
  double region_radii = 1.0;  // a region: the source vertices within this many sampling radii of the tip
  int max_points = 150;       // region vertices used (every k-th by index beyond this)
  // Every starting rotation first runs coarse_iterations ICP iterations on about coarse_points of the
  // region's points; the fine_starts best then run `iterations` more on all of them. 4-5 times faster
  // than 15 iterations of every start on all points (2-4 s a TOPKIDS pair), with the same SCAPE and
  // TOPKIDS means to 0.1 edge; two near ties went the other way (NOTES.md section 40). Stopping a start
  // early when its median was twice the best so far missed right fits (SCAPE 006->007 with tunnels).
  int coarse_points = 40;
  int coarse_iterations = 8;
  int fine_starts = 4;
  int iterations = 15;
  // Starting rotations: the 24 rotations of the cube, and the same composed with a fixed oblique
  // rotation of 0.6 rad (48 in all).
  int start_sets = 2;
  // The tip is also placed at the target's AGD maximum nearest its image (ShapeData::agd_maxima: the
  // maxima of the field T's own extremities were drawn from, as S's tips were), when one lies within
  // this many of T's sampling radii, and a share of the gain in fit counts (snap_share); 0: at the image
  // alone. ICP slides only a few edges: on TOPKIDS kid09 a hand's region fits at 0.08 edges with its
  // tip within 6 edges of the true image and at 0.5-0.67 from 8 edges on, so the candidates' scores
  // ranked how precisely each placed that tip, not whether the hand fits (the right candidates, 7-15
  // edges off, lost to a map that swaps two extremities but placed the hand 5 edges off). Not in the
  // paper (NOTES.md section 65).
  double snap_radius = 1.0;
  // How much of the snap's gain counts: residual = fit at the image - snap_share x max(0, that - fit at
  // the snap). 1, the better of the two fits, takes away the precision the score also rewards, and that
  // precision ranks right candidates and carried the tunnels' 003->004 (seeds 1 and 2: 3.3 -> 23.3 and
  // 50.6 at 1, right at 0.25); 0.25 keeps them and makes kid09 right by a thin margin (keys 10.09
  // against 10.31), TOPKIDS 12.31 -> 10.73 (NOTES.md section 65).
  double snap_share = 0.25;
};

class ExtremityRigidity {
 public:
  // Regions around the first `extremities` samples of S (the brute force's extremities); a k-d tree
  // over T's vertices.
  ExtremityRigidity(const ShapeData& S, const ShapeData& T, int extremities, const RigidityOptions& options = {});
  ~ExtremityRigidity();
  ExtremityRigidity(const ExtremityRigidity&) = delete;
  ExtremityRigidity& operator=(const ExtremityRigidity&) = delete;

  // Best median closest-point distance (target mean edges) of extremity `e`'s region, its tip placed
  // at target vertex `t` and at t's snap (RigidityOptions::snap_radius), over every starting rotation.
  // Cached; thread-safe.
  double residual(int e, int t);
  // The AGD maximum of T that `t` snaps to; t itself when none lies within snap_radius (or the snap is
  // off: snap_radius or snap_share 0).
  int snap(int t) const;
  // Mean residual over the extremities, each at its image in `samples` (one match per source sample,
  // in sample order, as PolishResult::map). The residuals missing from the cache are computed in
  // parallel. Extremities without an image are left out; none: 0.
  double score(const SparseMap& samples);

 private:
  double compute(int e, int t) const;
  double fit(int e, int t);  // compute(e, t), cached

  const ShapeData& S_;
  const ShapeData& T_;
  RigidityOptions options_;
  std::vector<Eigen::Matrix3Xd> regions_;  // per extremity: region points relative to the tip
  std::vector<int> tips_;
  std::vector<Eigen::Matrix3d> starts_;
  struct Tree;
  std::unique_ptr<Tree> tree_;
  std::vector<int> snap_;  // per target vertex: snap(t)
  std::map<std::pair<int, int>, double> cache_;
  std::mutex mutex_;
};

}  // namespace reodesic
