// Thin non-separating rings, cut where they bring the geodesics closest to the clean shape's
// (handle_cut.h; not in the paper, NOTES.md section 36).
#include "reodesic/geodesic/handle_cut.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <queue>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/sampling/farthest_point.h"

namespace reodesic {
namespace {

using Edge = std::pair<int, int>;
Edge undirected(int a, int b) { return a < b ? Edge{a, b} : Edge{b, a}; }

// The faces round each vertex, in compressed-row form.
struct VertexFaces {
  std::vector<int> offsets, faces;
};
VertexFaces vertex_faces(const Mesh& mesh) {
  VertexFaces vf;
  vf.offsets.assign(static_cast<std::size_t>(mesh.num_vertices()) + 1, 0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ++vf.offsets[static_cast<std::size_t>(mesh.F(f, k)) + 1];
  for (std::size_t v = 0; v + 1 < vf.offsets.size(); ++v) vf.offsets[v + 1] += vf.offsets[v];
  vf.faces.resize(static_cast<std::size_t>(vf.offsets.back()));
  std::vector<int> at(vf.offsets.begin(), vf.offsets.end() - 1);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) vf.faces[static_cast<std::size_t>(at[static_cast<std::size_t>(mesh.F(f, k))]++)] = f;
  return vf;
}

// Per-thread scratch: marks by stamp, so nothing of size #V is cleared per ball.
struct Scratch {
  std::vector<int> in_ball, seen;  // stamps
  std::vector<double> dist;
  std::vector<int> label;
  int ball_stamp = 0, seen_stamp = 0;
  explicit Scratch(int n)
      : in_ball(static_cast<std::size_t>(n), 0), seen(static_cast<std::size_t>(n), 0),
        dist(static_cast<std::size_t>(n), kUnreachable), label(static_cast<std::size_t>(n), -1) {}
};

// A ball grown by Dijkstra from its centre: the vertices in the order they settle, with distances.
struct Ball {
  std::vector<int> order;
  std::vector<double> dist;
};
Ball grow_ball(const EdgeGraph& graph, int center, double radius, Scratch& s) {
  Ball ball;
  std::vector<int> touched;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  ++s.seen_stamp;
  s.dist[static_cast<std::size_t>(center)] = 0;
  touched.push_back(center);
  heap.push({0.0, center});
  while (!heap.empty()) {
    const auto [d, u] = heap.top();
    heap.pop();
    if (s.seen[static_cast<std::size_t>(u)] == s.seen_stamp || d > s.dist[static_cast<std::size_t>(u)]) continue;
    s.seen[static_cast<std::size_t>(u)] = s.seen_stamp;
    ball.order.push_back(u);
    ball.dist.push_back(d);
    for (int e = graph.offsets[static_cast<std::size_t>(u)]; e < graph.offsets[static_cast<std::size_t>(u) + 1]; ++e) {
      const int w = graph.neighbors[static_cast<std::size_t>(e)];
      const double nd = d + graph.lengths[static_cast<std::size_t>(e)];
      if (nd <= radius && nd < s.dist[static_cast<std::size_t>(w)]) {
        if (s.dist[static_cast<std::size_t>(w)] == kUnreachable) touched.push_back(w);
        s.dist[static_cast<std::size_t>(w)] = nd;
        heap.push({nd, w});
      }
    }
  }
  for (int v : touched) s.dist[static_cast<std::size_t>(v)] = kUnreachable;
  return ball;
}

// The boundary loops of the faces all of whose vertices are in the ball (s.in_ball == s.ball_stamp):
// the vertex sets of the connected components of the boundary edges.
std::vector<std::vector<int>> boundary_loops(const Mesh& mesh, const VertexFaces& vf, const std::vector<int>& members,
                                             const Scratch& s) {
  auto inside = [&](int v) { return s.in_ball[static_cast<std::size_t>(v)] == s.ball_stamp; };
  std::map<Edge, int> count;
  for (int v : members)
    for (int i = vf.offsets[static_cast<std::size_t>(v)]; i < vf.offsets[static_cast<std::size_t>(v) + 1]; ++i) {
      const int f = vf.faces[static_cast<std::size_t>(i)];
      const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
      if (!inside(a) || !inside(b) || !inside(c) || std::min({a, b, c}) != v) continue;  // each face once
      ++count[undirected(a, b)];
      ++count[undirected(b, c)];
      ++count[undirected(c, a)];
    }
  std::map<int, std::vector<int>> adjacent;
  for (const auto& [e, n] : count)
    if (n == 1) {
      adjacent[e.first].push_back(e.second);
      adjacent[e.second].push_back(e.first);
    }
  std::vector<std::vector<int>> loops;
  std::map<int, bool> done;
  for (const auto& [v, next] : adjacent) {
    if (done[v]) continue;
    std::vector<int> loop, stack{v};
    done[v] = true;
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      loop.push_back(x);
      for (int y : adjacent[x])
        if (!done[y]) {
          done[y] = true;
          stack.push_back(y);
        }
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

// The region outside the ball reached from a loop's outer neighbours: its size (stopping at `cap`), and
// which other loops' outer neighbours it reaches (s.label holds the loop of each outer neighbour).
struct Outside {
  int size = 0;
  std::vector<int> reaches;  // loop indices
};
Outside explore_outside(const EdgeGraph& graph, const std::vector<int>& seeds, int cap, Scratch& s) {
  Outside out;
  ++s.seen_stamp;
  std::vector<int> stack;
  for (int v : seeds)
    if (s.seen[static_cast<std::size_t>(v)] != s.seen_stamp) {
      s.seen[static_cast<std::size_t>(v)] = s.seen_stamp;
      stack.push_back(v);
    }
  while (!stack.empty() && out.size < cap) {
    const int x = stack.back();
    stack.pop_back();
    ++out.size;
    if (const int l = s.label[static_cast<std::size_t>(x)]; l >= 0) out.reaches.push_back(l);
    for (int e = graph.offsets[static_cast<std::size_t>(x)]; e < graph.offsets[static_cast<std::size_t>(x) + 1]; ++e) {
      const int y = graph.neighbors[static_cast<std::size_t>(e)];
      if (s.in_ball[static_cast<std::size_t>(y)] == s.ball_stamp || s.seen[static_cast<std::size_t>(y)] == s.seen_stamp) continue;
      s.seen[static_cast<std::size_t>(y)] = s.seen_stamp;
      stack.push_back(y);
    }
  }
  std::sort(out.reaches.begin(), out.reaches.end());
  out.reaches.erase(std::unique(out.reaches.begin(), out.reaches.end()), out.reaches.end());
  return out;
}

// The ball of `members` (marked in s.in_ball) as a ring: its sides are the boundary loops of 3 or more
// vertices whose outside reaches far (more than the ball's size); small outside pockets (a vertex the
// ball's front has not reached yet, enclosed) are absorbed into the ball. Returns the cut edges when
// two sides are connected outside the ball (the ring separates nothing), else nothing.
std::vector<Edge> ring_cut(const Mesh& mesh, const EdgeGraph& graph, const VertexFaces& vf, std::vector<int> members,
                           bool want_edges, Scratch& s) {
  const std::vector<std::vector<int>> loops = boundary_loops(mesh, vf, members, s);
  if (loops.size() < 2) return {};
  // Each loop's outer neighbours, labelled by loop.
  std::vector<std::vector<int>> seeds(loops.size());
  std::vector<int> labelled;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    if (loops[l].size() < 3) continue;
    for (int v : loops[l])
      for (int e = graph.offsets[static_cast<std::size_t>(v)]; e < graph.offsets[static_cast<std::size_t>(v) + 1]; ++e) {
        const int w = graph.neighbors[static_cast<std::size_t>(e)];
        if (s.in_ball[static_cast<std::size_t>(w)] == s.ball_stamp || s.label[static_cast<std::size_t>(w)] >= 0) continue;
        s.label[static_cast<std::size_t>(w)] = static_cast<int>(l);
        labelled.push_back(w);
        seeds[l].push_back(w);
      }
  }
  const int cap = 2 * static_cast<int>(members.size()) + 16;
  std::vector<int> sides;  // loops whose outside is large
  bool connected = false;
  std::vector<std::vector<int>> pockets;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    if (seeds[l].empty()) continue;
    const Outside out = explore_outside(graph, seeds[l], cap, s);
    if (out.size >= cap) {
      sides.push_back(static_cast<int>(l));
      for (int r : out.reaches)
        if (r != static_cast<int>(l)) connected = true;
    } else if (want_edges) {
      pockets.push_back(seeds[l]);
    }
  }
  for (int w : labelled) s.label[static_cast<std::size_t>(w)] = -1;
  const bool ring = connected && sides.size() >= 2;
  // Asked only whether it is a ring: a placeholder edge says yes.
  if (!ring || !want_edges) return ring ? std::vector<Edge>{{-1, -1}} : std::vector<Edge>{};

  // Absorb the pockets (small enclosed regions outside the ball) so that no path crosses the split
  // through them.
  for (const auto& pocket_seeds : pockets) {
    std::vector<int> stack;
    for (int v : pocket_seeds)
      if (s.in_ball[static_cast<std::size_t>(v)] != s.ball_stamp) {
        s.in_ball[static_cast<std::size_t>(v)] = s.ball_stamp;
        members.push_back(v);
        stack.push_back(v);
      }
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (int e = graph.offsets[static_cast<std::size_t>(x)]; e < graph.offsets[static_cast<std::size_t>(x) + 1]; ++e) {
        const int y = graph.neighbors[static_cast<std::size_t>(e)];
        if (s.in_ball[static_cast<std::size_t>(y)] == s.ball_stamp) continue;
        s.in_ball[static_cast<std::size_t>(y)] = s.ball_stamp;
        members.push_back(y);
        stack.push_back(y);
      }
    }
  }
  // Each ball vertex takes its nearest side (multi-source Dijkstra inside the ball from the sides'
  // loops); the edges between vertices of different sides are the cut.
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (int v : members) {
    s.dist[static_cast<std::size_t>(v)] = kUnreachable;
    s.label[static_cast<std::size_t>(v)] = -1;
  }
  for (int l : sides)
    for (int v : loops[static_cast<std::size_t>(l)]) {
      s.dist[static_cast<std::size_t>(v)] = 0;
      s.label[static_cast<std::size_t>(v)] = l;
      heap.push({0.0, v});
    }
  while (!heap.empty()) {
    const auto [d, u] = heap.top();
    heap.pop();
    if (d > s.dist[static_cast<std::size_t>(u)]) continue;
    for (int e = graph.offsets[static_cast<std::size_t>(u)]; e < graph.offsets[static_cast<std::size_t>(u) + 1]; ++e) {
      const int w = graph.neighbors[static_cast<std::size_t>(e)];
      if (s.in_ball[static_cast<std::size_t>(w)] != s.ball_stamp) continue;
      const double nd = d + graph.lengths[static_cast<std::size_t>(e)];
      if (nd < s.dist[static_cast<std::size_t>(w)]) {
        s.dist[static_cast<std::size_t>(w)] = nd;
        s.label[static_cast<std::size_t>(w)] = s.label[static_cast<std::size_t>(u)];
        heap.push({nd, w});
      }
    }
  }
  std::vector<Edge> edges;
  for (int v : members)
    for (int e = graph.offsets[static_cast<std::size_t>(v)]; e < graph.offsets[static_cast<std::size_t>(v) + 1]; ++e) {
      const int w = graph.neighbors[static_cast<std::size_t>(e)];
      if (v < w && s.in_ball[static_cast<std::size_t>(w)] == s.ball_stamp &&
          s.label[static_cast<std::size_t>(v)] != s.label[static_cast<std::size_t>(w)])
        edges.push_back({v, w});
    }
  for (int v : members) {
    s.dist[static_cast<std::size_t>(v)] = kUnreachable;
    s.label[static_cast<std::size_t>(v)] = -1;
  }
  return edges;
}

// Marks the first `count` vertices of `ball` as the ball (a new stamp) and returns them.
std::vector<int> mark(const Ball& ball, std::size_t count, Scratch& s) {
  ++s.ball_stamp;
  std::vector<int> members(ball.order.begin(), ball.order.begin() + static_cast<std::ptrdiff_t>(count));
  for (int v : members) s.in_ball[static_cast<std::size_t>(v)] = s.ball_stamp;
  return members;
}

bool is_connected(const EdgeGraph& graph) {
  const int n = graph.num_vertices();
  if (n == 0) return true;
  int start = 0;
  while (start < n && graph.offsets[static_cast<std::size_t>(start)] == graph.offsets[static_cast<std::size_t>(start) + 1]) ++start;
  if (start == n) return true;
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  std::vector<int> stack{start};
  seen[static_cast<std::size_t>(start)] = 1;
  int reached = 0;
  while (!stack.empty()) {
    const int x = stack.back();
    stack.pop_back();
    ++reached;
    for (int e = graph.offsets[static_cast<std::size_t>(x)]; e < graph.offsets[static_cast<std::size_t>(x) + 1]; ++e) {
      const int y = graph.neighbors[static_cast<std::size_t>(e)];
      if (!seen[static_cast<std::size_t>(y)]) {
        seen[static_cast<std::size_t>(y)] = 1;
        stack.push_back(y);
      }
    }
  }
  // Isolated vertices (referenced by no edge) do not count against connectivity.
  int isolated = 0;
  for (int v = 0; v < n; ++v)
    if (graph.offsets[static_cast<std::size_t>(v)] == graph.offsets[static_cast<std::size_t>(v) + 1] && !seen[static_cast<std::size_t>(v)]) ++isolated;
  return reached + isolated == n;
}

}  // namespace

DistanceProfile distance_profile(const Mesh& mesh, const EdgeGraph& graph, const Eigen::VectorXd& mass,
                                 const HandleCutOptions& options, double range) {
  // Farthest-point sources from the vertex farthest (in space) from the centroid: the same rule on
  // both shapes, so their profiles differ only by the shapes.
  const Eigen::RowVector3d centroid = mesh.V.colwise().mean();
  int seed = 0;
  (mesh.V.rowwise() - centroid).rowwise().squaredNorm().maxCoeff(&seed);
  SamplingOptions sampling;
  sampling.num_samples = std::min(options.profile_samples, graph.num_vertices());
  sampling.seed_vertex = seed;
  const GeodesicTable table = farthest_point_sampling(graph, sampling);
  if (range <= 0) {
    double largest = 0;
    for (Eigen::Index i = 0; i < table.dist.size(); ++i)
      if (std::isfinite(table.dist.data()[i])) largest = std::max(largest, table.dist.data()[i]);
    range = 1.5 * largest;
  }
  DistanceProfile p;
  p.range = range;
  const int bins = std::max(8, options.profile_bins);
  std::vector<double> histogram(static_cast<std::size_t>(bins), 0.0);
  double total = 0;
  for (int r = 0; r < table.num_sources(); ++r)
    for (int v = 0; v < graph.num_vertices(); ++v) {
      const double d = table.dist(r, v);
      if (!std::isfinite(d)) continue;
      const int b = std::clamp(static_cast<int>(d / range * bins), 0, bins - 1);
      histogram[static_cast<std::size_t>(b)] += mass[v];
      total += mass[v];
    }
  p.cdf.resize(histogram.size());
  double running = 0;
  for (std::size_t b = 0; b < histogram.size(); ++b) {
    running += histogram[b];
    p.cdf[b] = total > 0 ? running / total : 0;
  }
  return p;
}

double profile_distance(const DistanceProfile& a, const DistanceProfile& b) {
  const std::size_t n = std::min(a.cdf.size(), b.cdf.size());
  if (n == 0) return 0;
  double area = 0;
  for (std::size_t i = 0; i < n; ++i) area += std::abs(a.cdf[i] - b.cdf[i]);
  return area * a.range / static_cast<double>(n);
}

EdgeGraph without_edges(const EdgeGraph& graph, const std::vector<std::pair<int, int>>& edges) {
  std::vector<Edge> gone;
  for (const auto& [a, b] : edges) gone.push_back(undirected(a, b));
  std::sort(gone.begin(), gone.end());
  EdgeGraph out;
  out.offsets.assign(graph.offsets.size(), 0);
  for (int v = 0; v < graph.num_vertices(); ++v) {
    for (int e = graph.offsets[static_cast<std::size_t>(v)]; e < graph.offsets[static_cast<std::size_t>(v) + 1]; ++e) {
      const int w = graph.neighbors[static_cast<std::size_t>(e)];
      if (std::binary_search(gone.begin(), gone.end(), undirected(v, w))) continue;
      out.neighbors.push_back(w);
      out.lengths.push_back(graph.lengths[static_cast<std::size_t>(e)]);
    }
    out.offsets[static_cast<std::size_t>(v) + 1] = static_cast<int>(out.neighbors.size());
  }
  return out;
}

std::vector<HandleRing> handle_rings(const Mesh& mesh, const EdgeGraph& graph, const HandleCutOptions& options) {
  const int n = graph.num_vertices();
  const double edge = graph.mean_edge_length();
  const double r_max = options.max_radius_edges * edge;
  const VertexFaces vf = vertex_faces(mesh);
  std::vector<double> found(static_cast<std::size_t>(n), -1);  // per centre: the ring's radius, or -1
  tbb::enumerable_thread_specific<Scratch> scratch([n] { return Scratch(n); });
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 64), [&](const tbb::blocked_range<int>& range) {
    Scratch& s = scratch.local();
    for (int c = range.begin(); c < range.end(); ++c) {
      const Ball ball = grow_ball(graph, c, r_max, s);
      // Euler characteristic of the complex the settled vertices span, grown vertex by vertex.
      ++s.ball_stamp;
      const int stamp = s.ball_stamp;
      long chi = 0;
      double next_check = options.min_radius_edges * edge;
      for (std::size_t i = 0; i <= ball.order.size(); ++i) {
        const bool last = i == ball.order.size();
        if (last || ball.dist[i] > next_check) {
          if (chi <= 0 && i > 0) {
            // The radius step is reached with a ball that is no disc: is it a handle's ring?
            std::vector<int> members(ball.order.begin(), ball.order.begin() + static_cast<std::ptrdiff_t>(i));
            if (!ring_cut(mesh, graph, vf, members, false, s).empty()) {
              found[static_cast<std::size_t>(c)] = next_check;
              break;
            }
          }
          if (last) break;
          while (ball.dist[i] > next_check) next_check += options.radius_step_edges * edge;
          if (next_check > r_max + 1e-12) break;
        }
        const int x = ball.order[i];
        chi += 1;
        for (int e = graph.offsets[static_cast<std::size_t>(x)]; e < graph.offsets[static_cast<std::size_t>(x) + 1]; ++e)
          if (s.in_ball[static_cast<std::size_t>(graph.neighbors[static_cast<std::size_t>(e)])] == stamp) chi -= 1;
        for (int k = vf.offsets[static_cast<std::size_t>(x)]; k < vf.offsets[static_cast<std::size_t>(x) + 1]; ++k) {
          const int f = vf.faces[static_cast<std::size_t>(k)];
          int others = 0;
          for (int j = 0; j < 3; ++j)
            if (const int y = mesh.F(f, j); y != x && s.in_ball[static_cast<std::size_t>(y)] == stamp) ++others;
          if (others == 2) chi += 1;
        }
        s.in_ball[static_cast<std::size_t>(x)] = stamp;
      }
    }
  });

  // Thinnest first (ties by centre); a centre inside a kept ring's ball is the same ring.
  std::vector<int> centers;
  for (int c = 0; c < n; ++c)
    if (found[static_cast<std::size_t>(c)] > 0) centers.push_back(c);
  std::stable_sort(centers.begin(), centers.end(),
                   [&](int a, int b) { return found[static_cast<std::size_t>(a)] < found[static_cast<std::size_t>(b)]; });
  std::vector<HandleRing> rings;
  std::vector<std::vector<int>> kept_balls;
  Scratch s(n);
  for (int c : centers) {
    if (static_cast<int>(rings.size()) >= options.max_candidates) break;
    bool covered = false;
    for (const auto& members : kept_balls)
      if (std::binary_search(members.begin(), members.end(), c)) covered = true;
    if (covered) continue;
    HandleRing ring;
    ring.center = c;
    ring.radius = found[static_cast<std::size_t>(c)];
    const Ball ball = grow_ball(graph, c, ring.radius, s);
    std::vector<int> members = mark(ball, ball.order.size(), s);
    ring.edges = ring_cut(mesh, graph, vf, members, true, s);
    std::sort(members.begin(), members.end());
    kept_balls.push_back(std::move(members));
    if (!ring.edges.empty()) rings.push_back(std::move(ring));
  }
  return rings;
}

HandleCut cut_handles(const Mesh& noisy, const EdgeGraph& graph, const Eigen::VectorXd& mass,
                      const DistanceProfile& clean_profile, int count, const HandleCutOptions& options) {
  HandleCut out;
  if (count <= 0) return out;
  std::vector<HandleRing> rings = handle_rings(noisy, graph, options);
  out.candidates = static_cast<int>(rings.size());
  EdgeGraph current = graph;
  const double uncut = profile_distance(distance_profile(noisy, current, mass, options, clean_profile.range), clean_profile);
  out.distances.push_back(uncut);
  std::vector<char> used(rings.size(), 0);
  for (int step = 0; step < count; ++step) {
    std::vector<double> score(rings.size(), std::numeric_limits<double>::infinity());
    tbb::parallel_for(std::size_t{0}, rings.size(), [&](std::size_t i) {
      if (used[i]) return;
      const EdgeGraph cut = without_edges(current, rings[i].edges);
      if (!is_connected(cut)) return;  // homologous to a handle already cut: it would separate now
      score[i] = profile_distance(distance_profile(noisy, cut, mass, options, clean_profile.range), clean_profile);
    });
    const auto best = std::min_element(score.begin(), score.end());
    if (best == score.end() || !(*best < out.distances.back() - options.min_gain * uncut)) break;
    const std::size_t i = static_cast<std::size_t>(best - score.begin());
    used[i] = 1;
    current = without_edges(current, rings[i].edges);
    out.edges.insert(out.edges.end(), rings[i].edges.begin(), rings[i].edges.end());
    out.rings.push_back(rings[i]);
    out.distances.push_back(*best);
  }
  return out;
}

}  // namespace reodesic
