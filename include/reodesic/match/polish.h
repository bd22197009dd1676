#pragma once
// Polishing the farthest-point samples' images (not in the paper): once a map is roughly right, every
// sample's image is re-placed at the target vertex whose geodesic distances to the images of all the
// other samples best agree with the source's distances (weighted L1; the first sweep searches the
// whole target, later ones a ball around each image), all samples at once and repeated until none
// moves. With N = 50 samples spread over the shape each image is pinned
// by 49 distances, so the images settle within about an edge of the truth where the refined sparse map
// of Section 4.6.2 (pinned by the triplet and a dozen matches) stays 2-8 edges off (NOTES.md). The
// polished distortion also ranks the candidate maps: a wrong map (limbs swapped) cannot be polished
// into agreement, a right one can.
#include <deque>
#include <limits>
#include <map>
#include <vector>

#include "reodesic/match/correspondence.h"
#include "reodesic/match/shape_data.h"

namespace reodesic {

struct PolishOptions {
  bool enabled = true;
  int max_sweeps = 10;   // Jacobi sweeps; stops earlier once no image moves
  // Pair weights (sigma / (g_S(s_i, s_j) + sigma))^p, sigma the sampling radius: a near-isometry
  // changes a distance in proportion to its length, so near samples pin an image more precisely.
  // SCAPE 000->001: sample error 1.93 / 1.62 / 1.32 edges at p = 0 / 1 / 2 (NOTES.md).
  double weight_power = 2.0;
  double weight_sigma_radii = 1.0;  // sigma of the pair weights, in source sampling radii
  // Sweeps move the even-numbered images and the odd-numbered ones in turn (each against the others'
  // current places) instead of all at once: many near images moved together overshoot together.
  bool alternate_halves = false;
  // Sweeps after the first search the geodesic ball of this many target sampling radii around each
  // image (the first searches the whole target).
  double local_radius = 2.0;  // SCAPE 002->003: D_grd 7.32 at 1, 5.06 at 2 and with the whole target
  // Fold guard: an isometry is injective, so two samples at least `fold_source_radii` source sampling
  // radii apart cannot share an image (within `fold_target_radii` target sampling radii). The
  // polishing's weights favour near samples, and a cluster of wrong images (a hind leg on the tail:
  // TOSCA dog) then holds itself in place on top of right ones. With the guard on, of two such images
  // the one whose HKS (Section 4.8's f) disagrees with the place by more than `fold_hks_ratio` times
  // and `fold_hks_margin` more than the other's may not stay there or come back. Mirror partners (a
  // left and a right paw on one place) have equal HKS and are left to undo_mirror_folds: which one is
  // wrong is no local question, and forcing both away made the TOSCA centaur worse (NOTES.md 30, 31).
  bool fold_guard = false;
  double fold_source_radii = 2.0;
  double fold_target_radii = 0.5;
  double fold_hks_ratio = 2.0;
  double fold_hks_margin = 0.02;
  // Mirror folds (the ones the HKS does not decide, undo_mirror_folds): the member sent away may not
  // come within this many target sampling radii of the other's image. It must leave the limb: at 0.5
  // and 0.75 the TOSCA centaur's wrong hand stays on the right one's and the objective chooses wrong
  // (D_grd 8.6); from 1 on both the cat and the centaur come right (NOTES.md section 31).
  double apart_radii = 1.5;
  double mirror_source_radii = 2.0;  // mirror_folds: sources at least this far apart (source radii)
  // Shortcuts (not in the paper): a tunnel or a glued contact only shortens distances on its own
  // shape. With shortcut_sign +1 (the source has more handles) or -1 (the target has), a sample pair
  // whose distance on the other shape exceeds the one on the noisy shape by more than
  // shortcut_cap_radii target sampling radii costs only that cap (a one-sided truncated L1), and the
  // sweeps give it no weight while it stays beyond the cap (reweighted at every sweep). At cap 0 only
  // the side the noise cannot reach counts (the matcher's stage 5e). shortcut_sign 0: off.
  int shortcut_sign = 0;
  double shortcut_cap_radii = 0.0;
  // HKS prior (not in the paper): an image's cost adds the disagreement of Section 4.8's f (the HKS
  // averaged over the heat times, divided by its max) between the sample and the target vertex, scaled
  // so that a disagreement of 0.1 costs as much as every one of its pairs being hks_weight target
  // sampling radii off. On a pose that is not isometric the distances alone let the images slide
  // together (their optimum is off the truth: NOTES.md sections 12 and 26); the HKS ties each image to
  // the local shape. 0: off (NOTES.md section 48).
  double hks_weight = 0.0;
};

// One sample that must keep its image away from another's (a mirror fold undone): sample indices.
struct Apart {
  int leaver = -1;
  int keeper = -1;
};

struct PolishResult {
  SparseMap map;               // one match per source sample (sample order), polished
  double distortion = 0;       // mean |g_S(s_i, s_j) - g_T(t_i, t_j)| over sample pairs, unit-area units
  double objective = 0;        // the weighted distortion the sweeps minimise (with the HKS prior, if on)
  std::vector<double> residual;  // per sample: its weighted mean |g_S(s_i, s_j) - g_T(t_i, t_j)| over j (and its HKS prior)
  int sweeps = 0;
  int moved_last = 0;          // images that moved in the last sweep (0: converged)
};

// Geodesic rows on the target (floats) from polished images, shared by the polishing runs of one
// match: candidates that converge to the same vertices need their rows once. Bounded: beyond
// `capacity` rows (0: about 256 MB) the oldest ones not asked for are dropped.
class PolishRowCache {
 public:
  explicit PolishRowCache(const ShapeData& T, std::size_t capacity = 0);
  // Computes the missing rows of `vertices` (in parallel); they stay until evicted.
  void require(const std::vector<int>& vertices);
  const float* row(int v) const { return rows_.at(v).data(); }
  // Frees every row (the count of computed rows stays): once the polishing runs are over.
  void release();
  std::size_t computed_rows() const { return computed_rows_; }
  static constexpr float kInf = std::numeric_limits<float>::infinity();

 private:
  const ShapeData& T_;
  std::size_t capacity_;
  std::map<int, std::vector<float>> rows_;
  std::deque<int> order_;  // insertion order, oldest first
  std::size_t computed_rows_ = 0;
};

// One side of the polished distortion: the mean over sample pairs of max(0, sign (g_S - g_T)), twice
// (so that it reads as the two-sided mean where the differences fall both ways), unit-area units.
// A shortcut (tunnel, glue) only shortens distances on its shape, so where one shape has more
// handles, the side where that shape's distances are the longer is the one the noise does not reach:
// sign +1 when the source has more handles, -1 when the target has. T needs rows from the targets.
double sided_distortion(const ShapeData& S, const ShapeData& T, const SparseMap& polished, int sign);

// Pairs of matches that fold as the fold guard sees them: their sources at least fold_source_radii
// apart, their targets within fold_target_radii, and the HKS rule names the one that must leave. Both
// shapes need rows from the matches' vertices.
int fold_count(const ShapeData& S, const ShapeData& T, const SparseMap& polished, const PolishOptions& options);

// Folds the HKS rule does not decide (mirror partners on one place), as pairs of sample indices
// (i < j): their sources at least mirror_source_radii apart, their targets within fold_target_radii.
std::vector<std::pair<int, int>> mirror_folds(const ShapeData& S, const ShapeData& T, const SparseMap& polished,
                                              const PolishOptions& options);

// `start`: matches whose targets have distance rows on T (a robust map: the refined sparse map's
// anchors). The samples' first images are the Eq. (10) optimum (L1) against `start`, then the sweeps
// polish them against each other. Leaves distance rows on T for every final image.
// `cache`: rows shared with other runs on the same target (else a private cache).
// `apart`: samples whose images must stay apart_radii from another's, at every sweep and in the result.
PolishResult polish_samples(const ShapeData& S, ShapeData& T, const SparseMap& start, const PolishOptions& options,
                            PolishRowCache* cache = nullptr, const std::vector<Apart>& apart = {});

// The same polishing for any source vertices `points` (each with a distance row on S: ensure_rows), not
// just the sample table's: the first images are the Eq. (10) optimum against `start`, then every image
// is polished against all the others. polish_samples() is this with the samples.
PolishResult polish_points(const ShapeData& S, ShapeData& T, const std::vector<int>& points, const SparseMap& start,
                           const PolishOptions& options, PolishRowCache* cache = nullptr, const std::vector<Apart>& apart = {});

// Farthest-point sampling continued from S's samples up to `total` points (the samples first, in their
// order; ties to the lower vertex): each new point is the vertex of the samples' component farthest
// from all chosen so far. Leaves a distance row on S for every point (ensure_rows).
std::vector<int> farthest_points_beyond_samples(ShapeData& S, int total);

// Mirror folds undone (the matcher's stage 5d, not in the paper): an isometry is injective, so of two
// far samples on one image one is wrong, and where the HKS cannot say which (mirror partners), each
// in turn is sent apart_radii away from the other and the samples are polished again from `polished`;
// the lower objective wins and stays apart in later rounds, unless that way leaves a fold the HKS
// decides (fold_count); where both ways do, the map stays and no later fold is tried. Up to `rounds`
// folds, the first of mirror_folds each time. Returns how many were undone; `polished` is replaced
// where any was.
int undo_mirror_folds(const ShapeData& S, ShapeData& T, PolishResult& polished, const PolishOptions& options,
                      int rounds, PolishRowCache* cache = nullptr);

}  // namespace reodesic
