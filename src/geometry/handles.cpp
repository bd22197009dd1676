// Stage 0: short non-separating cycles cut and capped (handles.h).
#include "reodesic/geometry/handles.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include <boost/sort/spreadsort/integer_sort.hpp>
#include <tbb/parallel_for.h>

#include "reodesic/core/disjoint_sets.h"
#include "reodesic/core/errors.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/geometry/edge_faces.h"
#include "reodesic/geometry/normalize.h"
#include "reodesic/sampling/farthest_point.h"
#include "reodesic/spectral/laplacian.h"
#include "reodesic/spectral/spectrum.h"

namespace reodesic {
namespace {

// The surface as the cycle search sees it: every undirected edge with its length and its two dual
// nodes (the faces on either side; a boundary edge's outer node is its boundary loop, so that each
// boundary counts as a closed cap), and the vertices no cycle may pass.
struct Surface {
  struct Edge {
    int a, b;
    double length;
    int dual[2];  // -1: a non-manifold edge, in no loop of the dual
  };
  std::vector<Edge> edges;                               // sorted by (a, b)
  std::unordered_map<std::uint64_t, EdgeFaces> faces;    // per edge key
  std::vector<char> blocked;                             // boundary or non-manifold vertices
  int nodes = 0;                                         // faces, then one node per boundary loop
};

Surface surface_of(const Mesh& m) {
  Surface s;
  const int n = m.num_vertices(), nf = m.num_faces();
  s.faces = edge_faces(m);
  s.blocked.assign(static_cast<std::size_t>(n), 0);
  DisjointSets boundary(n);
  for (const auto& [key, ef] : s.faces) {
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
    s.edges.push_back({a, b, (m.V.row(a) - m.V.row(b)).norm(), {-1, -1}});
    if (ef.count != 2) s.blocked[static_cast<std::size_t>(a)] = s.blocked[static_cast<std::size_t>(b)] = 1;
    if (ef.count == 1) boundary.unite(a, b);
  }
  std::sort(s.edges.begin(), s.edges.end(), [](const Surface::Edge& x, const Surface::Edge& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  std::unordered_map<int, int> loop_node;
  for (Surface::Edge& e : s.edges) {
    const EdgeFaces& ef = s.faces.at(edge_key(e.a, e.b));
    if (ef.count == 2) {
      e.dual[0] = ef.face[0];
      e.dual[1] = ef.face[1];
    } else if (ef.count == 1) {
      const auto [it, fresh] = loop_node.try_emplace(boundary.find(e.a), nf + static_cast<int>(loop_node.size()));
      e.dual[0] = ef.face[0];
      e.dual[1] = it->second;
    }
  }
  s.nodes = nf + static_cast<int>(loop_node.size());
  // A vertex whose faces form more than one fan (a pinch): a loop through it need not bound a handle.
  const std::vector<char> pinched = pinched_vertices(m);
  for (int v = 0; v < n; ++v) s.blocked[static_cast<std::size_t>(v)] |= pinched[static_cast<std::size_t>(v)];
  return s;
}

struct Cycle {
  double length = std::numeric_limits<double>::infinity();
  std::vector<int> vertices;  // closed: the last is adjacent to the first
};

// The shortest non-separating cycle through base point v (greedy homology basis), its stem dropped.
Cycle shortest_through(const Surface& s, const EdgeGraph& graph, int v) {
  std::vector<int> pred;
  const std::vector<double> d = dijkstra(graph, v, {}, &pred);
  struct Candidate {
    double loop;
    int edge;
  };
  std::vector<Candidate> candidates;
  for (std::size_t e = 0; e < s.edges.size(); ++e) {
    const Surface::Edge& x = s.edges[e];
    if (x.dual[0] < 0 || pred[static_cast<std::size_t>(x.a)] == x.b || pred[static_cast<std::size_t>(x.b)] == x.a) continue;
    if (!std::isfinite(d[static_cast<std::size_t>(x.a)]) || !std::isfinite(d[static_cast<std::size_t>(x.b)])) continue;
    candidates.push_back({d[static_cast<std::size_t>(x.a)] + d[static_cast<std::size_t>(x.b)] + x.length, static_cast<int>(e)});
  }
  // The dual spanning tree greedily from the longest loop down; the rest close the basis. The order is
  // the longest loop first, the lower edge first among equals; a radix sort on the loop's bits (a
  // non-negative double's bits order as it does) gives it in a third of std::sort's time.
  auto descending = [](const Candidate& c) { return ~std::bit_cast<std::uint64_t>(c.loop); };
  boost::sort::spreadsort::integer_sort(
      candidates.begin(), candidates.end(), [&](const Candidate& c, unsigned shift) { return descending(c) >> shift; },
      [&](const Candidate& a, const Candidate& b) {
        return descending(a) != descending(b) ? descending(a) < descending(b) : a.edge < b.edge;
      });
  DisjointSets dual(s.nodes);
  std::vector<Candidate> basis;
  for (const Candidate& c : candidates)
    if (!dual.unite(s.edges[static_cast<std::size_t>(c.edge)].dual[0], s.edges[static_cast<std::size_t>(c.edge)].dual[1])) basis.push_back(c);
  std::reverse(basis.begin(), basis.end());  // shortest loop first
  std::vector<char> on_path(d.size(), 0);
  Cycle best;
  for (const Candidate& c : basis) {
    const Surface::Edge& x = s.edges[static_cast<std::size_t>(c.edge)];
    std::vector<int> up_a{x.a}, up_b{x.b};
    while (pred[static_cast<std::size_t>(up_a.back())] >= 0) up_a.push_back(pred[static_cast<std::size_t>(up_a.back())]);
    for (int u : up_a) on_path[static_cast<std::size_t>(u)] = 1;
    while (!on_path[static_cast<std::size_t>(up_b.back())]) up_b.push_back(pred[static_cast<std::size_t>(up_b.back())]);
    for (int u : up_a) on_path[static_cast<std::size_t>(u)] = 0;
    const int meet = up_b.back();
    std::vector<int> cycle;
    for (int u : up_a) {  // a up to the meeting vertex, then reversed: meet .. a
      cycle.push_back(u);
      if (u == meet) break;
    }
    std::reverse(cycle.begin(), cycle.end());
    cycle.insert(cycle.end(), up_b.begin(), up_b.end() - 1);  // b .. the meeting vertex's child
    const bool usable = cycle.size() >= 3 && std::none_of(cycle.begin(), cycle.end(), [&](int u) { return s.blocked[static_cast<std::size_t>(u)]; });
    if (!usable) continue;
    best.length = c.loop - 2 * d[static_cast<std::size_t>(meet)];
    best.vertices = std::move(cycle);
    break;
  }
  return best;
}

// The faces on one side of the cycle at each of its vertices (walking round each from the face that
// the previous vertex's walk ended on); empty when the two sides do not close up (non-orientable).
std::vector<std::vector<int>> one_side(const Mesh& m, const Surface& s, const std::vector<int>& cycle) {
  const std::size_t L = cycle.size();
  auto other_face = [&](int a, int b, int f) {
    const EdgeFaces& ef = s.faces.at(edge_key(a, b));
    return ef.face[0] == f ? ef.face[1] : ef.face[0];
  };
  auto has = [&](int f, int v) { return m.F(f, 0) == v || m.F(f, 1) == v || m.F(f, 2) == v; };
  std::vector<std::vector<int>> side(L);
  const int start = s.faces.at(edge_key(cycle[0], cycle[1])).face[0];
  int f = start;
  for (std::size_t i = 1; i <= L; ++i) {
    const int c = cycle[i % L], p = cycle[i - 1], q = cycle[(i + 1) % L];
    int from = p;
    for (int steps = 0;; ++steps) {
      side[i % L].push_back(f);
      if (has(f, q)) break;
      int x = -1;
      for (int k = 0; k < 3; ++k)
        if (m.F(f, k) != c && m.F(f, k) != from) x = m.F(f, k);
      if (x < 0 || steps > 1000) return {};
      f = other_face(c, x, f);
      from = x;
    }
  }
  if (f != start) return {};
  return side;
}

// The stump beyond a cut loop, removed: a tunnel cut anywhere along its tube leaves a tube hanging
// from each mouth, which the farthest-point rule then takes for an extremity. Going out from the loop
// in bands one mean edge wide, a tube's bands hold about as many vertices as the loop; where a band
// holds `growth` times as many, the tube has met the body. The faces with a vertex nearer than that
// band go, and the new boundary (one simple loop, else nothing is removed) is returned for the cap.
// A loop cut where the body begins leaves no stump: its band grows at once and little is removed.
std::optional<std::vector<int>> remove_stump(Mesh& m, const std::vector<int>& loop, const std::vector<char>& keep_out,
                                             double edge, const HandleCutOptions& o) {
  const EdgeGraph graph = build_edge_graph(m);
  const std::vector<double> d = dijkstra_from_set(graph, loop);
  const int bands = std::max(1, static_cast<int>(std::ceil(o.stump_max_edges)));
  std::vector<int> count(static_cast<std::size_t>(bands) + 1, 0);
  for (double x : d)
    if (x < bands * edge) ++count[static_cast<std::size_t>(x / edge)];
  int mouth = -1;
  for (int k = 1; k <= bands && mouth < 0; ++k)
    if (count[static_cast<std::size_t>(k)] > o.stump_growth * static_cast<double>(loop.size())) mouth = k;
  if (mouth < 0) return std::nullopt;  // a tube longer than stump_max_edges, or no tube: leave it
  const double reach = mouth * edge;
  for (std::size_t v = 0; v < d.size(); ++v)
    if (keep_out[v] && d[v] < reach) return std::nullopt;  // another cut's loop is in the way
  std::vector<char> gone(static_cast<std::size_t>(m.num_faces()), 0);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) gone[static_cast<std::size_t>(f)] |= d[static_cast<std::size_t>(m.F(f, c))] < reach;
  // The new boundary: edges of kept faces whose other face is gone.
  const auto faces = edge_faces(m);
  std::unordered_map<int, std::vector<int>> next;
  for (const auto& [key, ef] : faces) {
    if (ef.count != 2 || gone[static_cast<std::size_t>(ef.face[0])] == gone[static_cast<std::size_t>(ef.face[1])]) continue;
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
    next[a].push_back(b);
    next[b].push_back(a);
  }
  if (next.size() < 3) return std::nullopt;
  for (const auto& [v, around] : next)
    if (around.size() != 2) return std::nullopt;
  std::vector<int> mouth_loop{std::min_element(next.begin(), next.end())->first};
  for (int prev = -1;;) {
    const int v = mouth_loop.back();
    const auto& around = next.at(v);
    const int w = around[0] != prev ? around[0] : around[1];
    if (w == mouth_loop.front()) break;
    if (mouth_loop.size() > next.size()) return std::nullopt;
    prev = v;
    mouth_loop.push_back(w);
  }
  if (mouth_loop.size() != next.size()) return std::nullopt;  // several loops
  Eigen::MatrixXi kept(m.num_faces(), 3);
  int k = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    if (!gone[static_cast<std::size_t>(f)]) kept.row(k++) = m.F.row(f);
  kept.conservativeResize(k, 3);
  m.F = std::move(kept);
  return mouth_loop;
}

// One cut along `cycle`: copies of its vertices take the faces on one side; with options.cap, the
// stump beyond each side removed and each side's loop (or the stump's mouth) closed by a fan round
// its centroid, wound against the face already on each edge.
void cut_along(HandleCut& h, const std::vector<int>& cycle, const std::vector<std::vector<int>>& side,
               double edge, const HandleCutOptions& options) {
  Mesh& m = h.mesh;
  const int n0 = m.num_vertices(), L = static_cast<int>(cycle.size());
  m.V.conservativeResize(n0 + L, 3);
  std::vector<int> copies(static_cast<std::size_t>(L));
  for (int i = 0; i < L; ++i) {
    const int v = cycle[static_cast<std::size_t>(i)];
    m.V.row(n0 + i) = m.V.row(v);
    copies[static_cast<std::size_t>(i)] = n0 + i;
    h.original.push_back(h.original[static_cast<std::size_t>(v)]);
    for (int f : side[static_cast<std::size_t>(i)])
      for (int corner = 0; corner < 3; ++corner)
        if (m.F(f, corner) == v) m.F(f, corner) = n0 + i;
  }
  if (!options.cap) return;
  std::vector<std::vector<int>> caps;
  const std::vector<int>& far_side = copies;
  for (const std::vector<int>* loop : {&cycle, &far_side}) {
    std::optional<std::vector<int>> mouth;
    if (options.remove_stumps) {
      // The other side's loop (or the mouth already found there) is kept out of the way.
      std::vector<char> keep_out(static_cast<std::size_t>(m.num_vertices()), 0);
      for (int v : loop == &cycle ? copies : cycle) keep_out[static_cast<std::size_t>(v)] = 1;
      for (const auto& c : caps)
        for (int v : c) keep_out[static_cast<std::size_t>(v)] = 1;
      mouth = remove_stump(m, *loop, keep_out, edge, options);
    }
    caps.push_back(mouth ? std::move(*mouth) : *loop);
  }
  std::unordered_set<std::uint64_t> directed;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      directed.insert((static_cast<std::uint64_t>(m.F(f, c)) << 32) | static_cast<std::uint32_t>(m.F(f, (c + 1) % 3)));
  int faces = m.num_faces();
  m.F.conservativeResize(faces + static_cast<int>(caps[0].size() + caps[1].size()), 3);
  for (const auto& loop : caps) {
    const int centre = m.num_vertices();
    m.V.conservativeResize(centre + 1, 3);
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    for (int v : loop) sum += m.V.row(v);
    m.V.row(centre) = sum / static_cast<double>(loop.size());
    h.original.push_back(h.original[static_cast<std::size_t>(loop.front())]);
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const int a = loop[i], b = loop[(i + 1) % loop.size()];
      if (directed.count((static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b))) m.F.row(faces++) << b, a, centre;
      else m.F.row(faces++) << a, b, centre;
    }
  }
}

bool same_shape(const HandleCut& a, const HandleCut& b) {
  return a.mesh.V.rows() == b.mesh.V.rows() && a.mesh.F.rows() == b.mesh.F.rows() && a.mesh.V == b.mesh.V &&
         a.mesh.F == b.mesh.F && a.original == b.original && a.loop_lengths == b.loop_lengths;
}

}  // namespace

// One round as a call searched it: the shape, its cycles from the base points, and the cuts made
// (per index into `found`).
struct HandleCutCache::Round {
  HandleCut input;
  std::vector<Cycle> found;
  std::map<std::size_t, HandleCut> cuts;
};

HandleCut cut_handles(const Mesh& mesh, int count, const HandleCutOptions& options,
                      const std::function<bool(const Mesh&)>& accept, const std::function<double(const Mesh&)>& score,
                      HandleCutCache* cache) {
  HandleCut out;
  out.mesh = mesh;
  out.original.resize(static_cast<std::size_t>(mesh.num_vertices()));
  std::iota(out.original.begin(), out.original.end(), 0);
  if (count <= 0 || mesh.num_faces() == 0) return out;
  const EdgeGraph input_graph = build_edge_graph(mesh);
  const double edge = input_graph.mean_edge_length();
  // Base points: farthest-point samples of the input (its vertices keep their indices in every round).
  SamplingOptions sampling;
  sampling.num_samples = std::max(1, std::min(options.basepoints, mesh.num_vertices()));
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (input_graph.offsets[static_cast<std::size_t>(v) + 1] > input_graph.offsets[static_cast<std::size_t>(v)]) {
      sampling.seed_vertex = v;
      break;
    }
  if (cache && cache->bases.empty()) cache->bases = farthest_point_sampling(input_graph, sampling).sources;
  const std::vector<int> bases = cache ? cache->bases : farthest_point_sampling(input_graph, sampling).sources;
  for (int round = 0; round < count; ++round) {
    // A shape an earlier call searched (in any round) keeps its cycles and cuts (HandleCutCache).
    std::shared_ptr<HandleCutCache::Round> memo;
    if (cache) {
      for (const auto& r : cache->rounds)
        if (same_shape(r->input, out)) memo = r;
      if (!memo) {
        memo = std::make_shared<HandleCutCache::Round>();
        memo->input = out;
        cache->rounds.push_back(memo);
      }
    }
    const Surface s = surface_of(out.mesh);
    std::vector<Cycle> searched;
    if (!memo || memo->found.empty()) {
      const EdgeGraph graph = build_edge_graph(out.mesh);
      searched.resize(bases.size());
      tbb::parallel_for(std::size_t{0}, bases.size(), [&](std::size_t i) { searched[i] = shortest_through(s, graph, bases[i]); });
      if (memo) memo->found = searched;
    }
    const std::vector<Cycle>& found = memo ? memo->found : searched;
    // The shortest over the base points (the first of equals) whose sides close up.
    std::vector<std::size_t> order(found.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return found[a].length < found[b].length; });
    // The candidates: the shortest cycle whose sides close up and, with a score, the next shortest
    // that lie elsewhere (HandleCutOptions::candidates); each is cut, and the lowest score wins.
    const int wanted = score ? std::max(1, options.candidates) : 1;
    std::vector<std::size_t> picked;
    std::vector<std::vector<std::vector<int>>> sides;
    std::vector<Eigen::RowVector3d> centroids;
    for (std::size_t k : order) {
      const Cycle& c = found[k];
      if (c.vertices.empty() || static_cast<int>(picked.size()) >= wanted) break;
      Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
      for (int v : c.vertices) centroid += out.mesh.V.row(v);
      centroid /= static_cast<double>(c.vertices.size());
      if (std::any_of(centroids.begin(), centroids.end(), [&](const Eigen::RowVector3d& other) {
            return (other - centroid).norm() < options.candidate_apart_edges * edge;
          }))
        continue;  // the same loop again, from another base point
      std::vector<std::vector<int>> side = one_side(out.mesh, s, c.vertices);
      if (side.empty()) continue;
      picked.push_back(k);
      sides.push_back(std::move(side));
      centroids.push_back(centroid);
    }
    // Each candidate cut and scored on its own (in parallel; the first of equal scores wins).
    std::vector<HandleCut> cuts(picked.size());
    std::vector<double> values(picked.size(), 0.0);
    tbb::parallel_for(std::size_t{0}, picked.size(), [&](std::size_t i) {
      const Cycle& c = found[picked[i]];
      const HandleCut* done = nullptr;
      if (memo)
        if (const auto it = memo->cuts.find(picked[i]); it != memo->cuts.end()) done = &it->second;
      if (done) {
        cuts[i] = *done;
      } else {
        cuts[i] = out;
        cut_along(cuts[i], c.vertices, sides[i], edge, options);
        cuts[i].loop_lengths.push_back(c.length / edge);
      }
      if (picked.size() > 1) values[i] = score(cuts[i].mesh);
    });
    if (memo)
      for (std::size_t i = 0; i < picked.size(); ++i) memo->cuts.try_emplace(picked[i], cuts[i]);
    std::optional<HandleCut> next;
    if (!picked.empty())
      next = std::move(cuts[static_cast<std::size_t>(std::min_element(values.begin(), values.end()) - values.begin())]);
    // The rounds stop at the first cut that is not taken: the next shortest loop is no better a handle.
    if (!next || (accept && !accept(next->mesh))) break;
    out = std::move(*next);
  }
  return out;
}

std::vector<double> unit_area_eigenvalues(const Mesh& mesh, int count) {
  try {
    const Mesh m = normalize_unit_area(mesh).mesh;
    SpectrumOptions so;
    so.num_eigenpairs = count;
    const Spectrum spectrum = laplacian_spectrum(cotan_laplacian(m), lumped_mass(m), so);
    return {spectrum.values.data(), spectrum.values.data() + spectrum.values.size()};
  } catch (const Error&) {
    return {};
  }
}

double spectral_distance(const std::vector<double>& lambda, const std::vector<double>& mu) {
  if (lambda.empty() || lambda.size() != mu.size()) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (std::size_t i = 0; i < lambda.size(); ++i) sum += std::abs(std::log(lambda[i] / mu[i]));
  return sum / static_cast<double>(lambda.size());
}

}  // namespace reodesic
