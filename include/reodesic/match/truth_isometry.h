#pragma once
// Is the truth the most isometric map? (A diagnosis, not in the paper.) Every choice the matcher makes
// between candidate maps (the brute force, the sparse maps, the finalists and their twins) prefers
// the map whose geodesic distances agree best (D_iso, Eqs. 7-8, and the polished distortion of
// polish.h). When the truth itself agrees worse than a wrong map does, no such choice can find it:
// the pair's poses are further from isometric than the wrong map is (SCAPE 008->009: the truth,
// polished, keeps 3.4 edges of distortion; the left-right and front-back composition, 2.4).
//
// truth_isometry() seeds the farthest-point samples of the source at their true images, and again at
// the images `map` gives them, polishes both seedings alike (polish.h), and reports both distortions.
//   truth < map: the truth was the better isometry, so a wrong map is the method's failure (it did not
//                generate or keep the right candidate);
//   truth > map: the data favour the wrong map; a method that scores isometry cannot pick the truth.
#include <utility>
#include <vector>

#include "reodesic/core/mesh.h"
#include "reodesic/match/polish.h"
#include "reodesic/match/shape_data.h"

namespace reodesic {

struct TruthIsometryOptions {
  ShapeOptions shape;    // the samples (N = 50, as the matcher's)
  PolishOptions polish;  // polished like the matcher's winner
};

struct TruthIsometry {
  int samples = 0;                    // source samples with a true image and an image in the map
  // Mean |g_S(s_i, s_j) - g_T(t_i, t_j)| over the pairs of those samples, in mean target edge lengths:
  double truth_seeded = 0;            // at the true images, as given
  double truth_polished = 0;          // after polishing from them
  double map_seeded = 0;              // at the map's images
  double map_polished = 0;            // after polishing from them
  // Mean distance in space from the polished truth samples to their true images (mean target edge
  // lengths): how far the objective's own optimum lies from the truth.
  double truth_polish_drift = 0;
};

// `map`: per source vertex a target vertex or -1. `truth`: lines (source, target); a source vertex's
// first line gives its true image. Samples unmatched by the map or absent from the truth are left out
// of both seedings. Throws InvalidInputError when fewer than 3 samples remain or an index is out of
// range (the shapes as for match()).
TruthIsometry truth_isometry(const Mesh& source, const Mesh& target, const std::vector<int>& map,
                             const std::vector<std::pair<int, int>>& truth, const TruthIsometryOptions& options = {});

}  // namespace reodesic
