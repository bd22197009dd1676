// Synthetic topological noise: tunnels and glued contacts between regions close in space but far
// along the surface. The hole-and-tube construction follows the figure's tunnel (src/shapes/figure.cpp),
// generalised to any mesh and any number of sites.
#include "reodesic/noise/perturb.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <Eigen/Geometry>
#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include "reodesic/core/errors.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/shapes/ring_zip.h"

namespace reodesic {
namespace {

using Vec3 = Eigen::Vector3d;

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}
std::uint64_t undirected_key(int a, int b) { return a < b ? edge_key(a, b) : edge_key(b, a); }

// Connectivity the site search and the cutting need, computed once.
struct Topology {
  std::vector<std::vector<int>> vertex_faces;
  std::unordered_map<std::uint64_t, int> edge_faces;  // undirected edge -> number of incident faces
  std::vector<Vec3> normals;                          // area-weighted vertex normals (zero if unused)
  std::vector<char> referenced;
};

Topology build_topology(const Mesh& mesh) {
  Topology t;
  t.vertex_faces.resize(mesh.num_vertices());
  t.normals.assign(mesh.num_vertices(), Vec3::Zero());
  t.referenced.assign(mesh.num_vertices(), 0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3 a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const Vec3 n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      t.vertex_faces[v].push_back(f);
      t.normals[v] += n;
      t.referenced[v] = 1;
      ++t.edge_faces[undirected_key(v, mesh.F(f, (k + 1) % 3))];
    }
  }
  for (Vec3& n : t.normals)
    if (n.norm() > 0) n.normalize();
  return t;
}

// A candidate site: ends a and b, Euclidean gap between them.
struct Site {
  int a = -1, b = -1;
  double gap = 0;
};

// Euclidean farthest-point sampling over the referenced vertices, from the lowest-index one.
std::vector<int> spread_vertices(const Mesh& mesh, const std::vector<char>& referenced, int count) {
  std::vector<int> out;
  std::vector<double> d(mesh.num_vertices(), std::numeric_limits<double>::infinity());
  int next = -1;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (referenced[v]) {
      next = v;
      break;
    }
  while (next >= 0 && static_cast<int>(out.size()) < count) {
    out.push_back(next);
    const Vec3 p = mesh.V.row(next);
    double far = 0;
    int far_v = -1;
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      if (!referenced[v]) continue;
      d[v] = std::min(d[v], (mesh.V.row(v).transpose() - p).norm());
      if (d[v] > far) {
        far = d[v];
        far_v = v;
      }
    }
    next = far_v;
  }
  return out;
}

// For each spread vertex a: its nearest vertex b with g(a, b) >= min_ratio |a - b|, a finite g (the
// same component), |a - b| <= max_gap, and facing normals. One Dijkstra per vertex, in parallel, each
// writing its own slot.
std::vector<Site> find_sites(const Mesh& mesh, const Topology& topo, const EdgeGraph& graph,
                             const PerturbOptions& options, double h) {
  const std::vector<int> ends = spread_vertices(mesh, topo.referenced, std::max(1, options.candidates));
  std::vector<Site> found(ends.size());
  const double max_gap = options.max_gap * h;
  tbb::parallel_for(std::size_t{0}, ends.size(), [&](std::size_t k) {
    const int a = ends[k];
    const std::vector<double> g = dijkstra(graph, a);
    const Vec3 pa = mesh.V.row(a), na = topo.normals[a];
    Site best;
    best.gap = std::numeric_limits<double>::infinity();
    for (int b = 0; b < mesh.num_vertices(); ++b) {
      if (!topo.referenced[b] || b == a || g[b] == kUnreachable) continue;
      const Vec3 d = mesh.V.row(b).transpose() - pa;
      const double gap = d.norm();
      if (gap > max_gap || gap >= best.gap || g[b] < options.min_ratio * gap || gap <= 0) continue;
      if (na.dot(d) < options.min_facing * gap || topo.normals[b].dot(-d) < options.min_facing * gap) continue;
      best = {a, b, gap};
    }
    if (best.a >= 0) found[k] = best;
  });
  std::vector<Site> sites;
  std::unordered_set<std::uint64_t> seen;
  for (const Site& s : found)
    if (s.a >= 0 && seen.insert(undirected_key(s.a, s.b)).second) sites.push_back(s);
  std::sort(sites.begin(), sites.end(), [](const Site& x, const Site& y) {
    return x.gap != y.gap ? x.gap < y.gap : std::pair(x.a, x.b) < std::pair(y.a, y.b);
  });
  return sites;
}

// Möller-Trumbore: does the segment p + t (q - p), t in (0, 1), meet the triangle?
bool segment_hits_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 dir = q - p, e1 = b - a, e2 = c - a;
  const Vec3 s = dir.cross(e2);
  const double det = e1.dot(s);
  if (std::abs(det) < 1e-300) return false;
  const Vec3 o = p - a;
  const double u = o.dot(s) / det;
  if (u < 0 || u > 1) return false;
  const Vec3 r = o.cross(e1);
  const double v = dir.dot(r) / det;
  if (v < 0 || u + v > 1) return false;
  const double t = e2.dot(r) / det;
  return t > 1e-9 && t < 1 - 1e-9;
}

// Faces within some face rings of a centre vertex and their boundary loop in the faces' orientation.
struct Disc {
  std::vector<int> faces;
  std::vector<int> vertices;  // every vertex of the disc's faces
  std::vector<int> loop;      // boundary, in the order the disc's faces traverse it, from its lowest vertex
};

// Grows face rings around `center` until the loop reaches `radius` (at most 8 rings). Empty when the
// region is not a disc bounded by one simple loop of interior manifold edges.
std::optional<Disc> grow_disc(const Mesh& mesh, const Topology& topo, int center, double radius) {
  std::optional<Disc> result;
  std::vector<char> in_face(mesh.num_faces(), 0);
  std::unordered_set<int> in_vertex{center};
  std::vector<int> frontier{center};
  Disc disc;
  for (int ring = 0; ring < 8; ++ring) {
    std::vector<int> next;
    for (int v : frontier)
      for (int f : topo.vertex_faces[v]) {
        if (in_face[f]) continue;
        in_face[f] = 1;
        disc.faces.push_back(f);
        for (int c = 0; c < 3; ++c)
          if (in_vertex.insert(mesh.F(f, c)).second) next.push_back(mesh.F(f, c));
      }
    frontier = std::move(next);

    std::unordered_set<std::uint64_t> half_edges;
    bool manifold = true;
    for (int f : disc.faces)
      for (int c = 0; c < 3; ++c) {
        const int u = mesh.F(f, c), w = mesh.F(f, (c + 1) % 3);
        half_edges.insert(edge_key(u, w));
        if (topo.edge_faces.at(undirected_key(u, w)) != 2) manifold = false;
      }
    if (!manifold) return std::nullopt;
    std::unordered_map<int, int> next_on_loop;
    for (int f : disc.faces)
      for (int c = 0; c < 3; ++c) {
        const int u = mesh.F(f, c), w = mesh.F(f, (c + 1) % 3);
        if (half_edges.count(edge_key(w, u))) continue;
        if (!next_on_loop.emplace(u, w).second) return std::nullopt;  // pinched
      }
    if (next_on_loop.empty()) return std::nullopt;  // the whole component
    int first = std::numeric_limits<int>::max();
    for (const auto& [from, to] : next_on_loop) first = std::min(first, from);
    disc.loop.clear();
    int v = first;
    do {
      disc.loop.push_back(v);
      const auto it = next_on_loop.find(v);
      if (it == next_on_loop.end() || disc.loop.size() > next_on_loop.size()) return std::nullopt;
      v = it->second;
    } while (v != first);
    if (disc.loop.size() != next_on_loop.size()) return std::nullopt;  // several loops
    const int faces = static_cast<int>(disc.faces.size());
    const int edges = (3 * faces + static_cast<int>(disc.loop.size())) / 2;
    if (static_cast<int>(in_vertex.size()) - edges + faces != 1) return std::nullopt;  // not a disc

    double reach = 0;
    for (int w : disc.loop) reach = std::max(reach, (mesh.V.row(w) - mesh.V.row(center)).norm());
    if (reach >= radius || ring == 7) break;
  }
  disc.vertices.assign(in_vertex.begin(), in_vertex.end());
  std::sort(disc.vertices.begin(), disc.vertices.end());
  return disc;
}

Eigen::MatrixXd loop_points(const Mesh& mesh, const std::vector<int>& loop) {
  Eigen::MatrixXd P(loop.size(), 3);
  for (std::size_t i = 0; i < loop.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = mesh.V.row(loop[i]);
  return P;
}

// Arc-length fractions along a closed loop, from 0 at loop[0] to 1 back at loop[0].
std::vector<double> loop_fractions(const Eigen::MatrixXd& P) {
  const Eigen::Index n = P.rows();
  std::vector<double> t(static_cast<std::size_t>(n) + 1, 0.0);
  for (Eigen::Index i = 0; i < n; ++i) t[i + 1] = t[i] + (P.row((i + 1) % n) - P.row(i)).norm();
  for (double& x : t) x /= t[n];
  return t;
}

Vec3 loop_point(const Eigen::MatrixXd& P, const std::vector<double>& t, double s) {
  const int n = static_cast<int>(P.rows());
  const int i = std::clamp(static_cast<int>(std::upper_bound(t.begin(), t.end(), s) - t.begin()) - 1, 0, n - 1);
  const double span = t[i + 1] - t[i];
  const double w = span > 0 ? (s - t[i]) / span : 0.0;
  return (1 - w) * P.row(i).transpose() + w * P.row((i + 1) % n).transpose();
}

// The far loop in the orientation of the remaining surface, rotated to line up with the near loop
// (offsets from the loop centroids compared at equal arc-length fractions).
std::vector<int> aligned_far_loop(const Mesh& mesh, const std::vector<int>& near, const std::vector<int>& far_disc_loop) {
  const std::vector<int> reversed(far_disc_loop.rbegin(), far_disc_loop.rend());
  const Eigen::MatrixXd A = loop_points(mesh, near);
  const Eigen::RowVector3d ca = A.colwise().mean();
  const auto ta = loop_fractions(A);
  const int m = static_cast<int>(reversed.size());
  double best_cost = std::numeric_limits<double>::infinity();
  int best_shift = 0;
  std::vector<int> rotated(m);
  for (int shift = 0; shift < m; ++shift) {
    for (int j = 0; j < m; ++j) rotated[j] = reversed[(j + shift) % m];
    const Eigen::MatrixXd B = loop_points(mesh, rotated);
    const Eigen::RowVector3d cb = B.colwise().mean();
    const auto tb = loop_fractions(B);
    double cost = 0;
    for (Eigen::Index i = 0; i < A.rows(); ++i)
      cost += ((A.row(i) - ca).transpose() - (loop_point(B, tb, ta[i]) - cb.transpose())).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best_shift = shift;
    }
  }
  for (int j = 0; j < m; ++j) rotated[j] = reversed[(j + best_shift) % m];
  return rotated;
}


struct Cut {
  Site site;
  Disc near, far;
  bool tube = true;  // false: glue (the loops zipped directly)
};

// Appends the tube (tunnel) or band (glue) of one cut; new vertices go to `extra`.
void join(const Mesh& mesh, const Topology& topo, const Cut& cut, int first_new, std::vector<Vec3>& extra,
          std::vector<std::array<int, 3>>& faces) {
  const std::vector<int>& near = cut.near.loop;
  const std::vector<int> far = aligned_far_loop(mesh, near, cut.far.loop);
  const Eigen::MatrixXd A = loop_points(mesh, near), B = loop_points(mesh, far);
  const auto ta = loop_fractions(A), tb = loop_fractions(B);
  if (!cut.tube) {
    zip_rings(near, ta, far, tb, faces);
    return;
  }
  const Vec3 ca = A.colwise().mean().transpose(), cb = B.colwise().mean().transpose();
  Vec3 na = Vec3::Zero(), nb = Vec3::Zero();
  for (int v : near) na += topo.normals[v];
  for (int v : far) nb += topo.normals[v];
  na.normalize();
  nb.normalize();
  const int n = static_cast<int>(near.size());
  double edge = 0;
  for (int i = 0; i < n; ++i) edge += (A.row((i + 1) % n) - A.row(i)).norm();
  edge /= n;
  const int rings = std::max(1, static_cast<int>(std::lround(cut.site.gap / edge)) - 1);
  // Axis: a cubic Hermite curve leaving the near side along its normal and entering the far side
  // against its normal; the ring shapes blend from the near loop's to the far loop's.
  const double length = (cb - ca).norm();
  auto axis_point = [&](double t) {
    const double h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t;
    const double h01 = -2 * t * t * t + 3 * t * t, h11 = t * t * t - t * t;
    return Vec3(h00 * ca + h10 * length * na + h01 * cb - h11 * length * nb);
  };
  std::vector<int> previous = near;
  for (int r = 0; r < rings; ++r) {
    const double t = (r + 1.0) / (rings + 1.0);
    const double s = t * t * (3 - 2 * t);
    const Vec3 c = axis_point(t);
    std::vector<int> ring(n);
    for (int i = 0; i < n; ++i) {
      ring[i] = first_new + static_cast<int>(extra.size());
      extra.push_back(c + (1 - s) * (A.row(i).transpose() - ca) + s * (loop_point(B, tb, ta[i]) - cb));
    }
    zip_rings(previous, ta, ring, ta, faces);
    previous = std::move(ring);
  }
  zip_rings(previous, ta, far, tb, faces);
}

}  // namespace

PerturbResult perturb(const Mesh& in, const PerturbOptions& options) {
  if (options.tunnels < 0 || options.glue < 0)
    throw InvalidInputError(fmt::format("perturb: tunnel and glue counts must be >= 0, got {} and {}",
                                        options.tunnels, options.glue));
  if (in.num_faces() == 0) throw InvalidInputError("perturb: the mesh has no faces");
  if (!(options.disc_radius > 0) || !(options.min_ratio > 0) || !(options.max_gap > 0))
    throw InvalidInputError("perturb: disc_radius, min_ratio and max_gap must be positive");
  const Topology topo = build_topology(in);
  PerturbResult result;
  result.mesh = in;
  const int wanted = options.tunnels + options.glue;
  if (wanted > 0) {
    const EdgeGraph graph = build_edge_graph(in);
    const double h = graph.mean_edge_length();
    const std::vector<Site> sites = find_sites(in, topo, graph, options, h);
    if (sites.empty())
      throw InvalidInputError(fmt::format(
          "perturb: no tunnel site: no two vertices within {} mean edge lengths face each other and are at least "
          "{} times farther apart along the surface (a sphere or a convex shape has none)",
          options.max_gap, options.min_ratio));

    // Glue first, from the closest sites, so that tunnels do not take them; then tunnels from all.
    std::mt19937_64 rng(options.seed);
    std::vector<Cut> cuts;
    std::vector<char> used(in.num_vertices(), 0);  // disc vertices of accepted cuts and their neighbours
    auto try_site = [&](const Site& s, bool tube) {
      for (const Cut& c : cuts)
        for (int e : {c.site.a, c.site.b})
          for (int x : {s.a, s.b})
            if ((in.V.row(e) - in.V.row(x)).norm() < options.min_separation * h) return false;
      const Vec3 pa = in.V.row(s.a), pb = in.V.row(s.b);
      auto near = grow_disc(in, topo, s.a, options.disc_radius * h);
      auto far = grow_disc(in, topo, s.b, options.disc_radius * h);
      if (!near || !far) return false;
      std::vector<char> near_mark(in.num_vertices(), 0);
      for (int v : near->vertices) {
        if (used[v]) return false;
        near_mark[v] = 1;
        for (int f : topo.vertex_faces[v])
          for (int c = 0; c < 3; ++c) near_mark[in.F(f, c)] = 1;
      }
      for (int v : far->vertices)
        if (used[v] || near_mark[v]) return false;
      std::vector<char> disc_face(in.num_faces(), 0);
      for (int f : near->faces) disc_face[f] = 1;
      for (int f : far->faces) disc_face[f] = 1;
      for (int f = 0; f < in.num_faces(); ++f)
        if (!disc_face[f] &&
            segment_hits_triangle(pa, pb, in.V.row(in.F(f, 0)), in.V.row(in.F(f, 1)), in.V.row(in.F(f, 2))))
          return false;
      for (const Disc* d : {&*near, &*far})
        for (int v : d->vertices) {
          used[v] = 1;
          for (int f : topo.vertex_faces[v])
            for (int c = 0; c < 3; ++c) used[in.F(f, c)] = 1;
        }
      cuts.push_back({s, std::move(*near), std::move(*far), tube});
      return true;
    };
    auto pick = [&](int count, double max_gap, bool tube, const char* what) {
      std::vector<std::size_t> pool;
      for (std::size_t k = 0; k < sites.size(); ++k)
        if (sites[k].gap <= max_gap) pool.push_back(k);
      // A random order that favours short gaps: weighted sampling without replacement (Efraimidis and
      // Spirakis: key u^(1/w), largest first) with weight w = (shortest gap / gap)^2, from the engine's
      // raw output so that it is the same on every platform.
      std::vector<double> key(sites.size(), 0.0);
      for (std::size_t k : pool) {
        const double u = (static_cast<double>(rng() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
        const double w = std::pow(sites.front().gap / sites[k].gap, 2.0);
        key[k] = std::log(u) / w;
      }
      std::stable_sort(pool.begin(), pool.end(), [&](std::size_t x, std::size_t y) { return key[x] > key[y]; });
      int accepted = 0;
      for (std::size_t k = 0; k < pool.size() && accepted < count; ++k)
        if (try_site(sites[pool[k]], tube)) ++accepted;
      if (accepted < count)
        throw InvalidInputError(fmt::format(
            "perturb: only {} of {} {} sites found ({} candidates within {} mean edge lengths; sites need a hole "
            "of radius {} that is a disc, {} apart from each other)",
            accepted, count, what, pool.size(), max_gap / h, options.disc_radius, options.min_separation));
    };
    pick(options.glue, std::min(options.glue_max_gap, options.max_gap) * h, false, "glue");
    pick(options.tunnels, options.max_gap * h, true, "tunnel");
    std::stable_partition(cuts.begin(), cuts.end(), [](const Cut& c) { return c.tube; });

    std::vector<char> removed(in.num_faces(), 0);
    for (const Cut& c : cuts)
      for (const Disc* d : {&c.near, &c.far})
        for (int f : d->faces) removed[f] = 1;
    std::vector<std::array<int, 3>> faces;
    for (int f = 0; f < in.num_faces(); ++f)
      if (!removed[f]) faces.push_back({in.F(f, 0), in.F(f, 1), in.F(f, 2)});
    std::vector<Vec3> extra;
    for (const Cut& c : cuts) {
      join(in, topo, c, in.num_vertices(), extra, faces);
      result.sites.emplace_back(c.site.a, c.site.b);
    }
    result.mesh.V.conservativeResize(in.num_vertices() + static_cast<Eigen::Index>(extra.size()), 3);
    for (std::size_t k = 0; k < extra.size(); ++k)
      result.mesh.V.row(in.num_vertices() + static_cast<Eigen::Index>(k)) = extra[k].transpose();
    result.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (std::size_t f = 0; f < faces.size(); ++f)
      result.mesh.F.row(static_cast<Eigen::Index>(f)) << faces[f][0], faces[f][1], faces[f][2];
  }
  std::vector<char> referenced(result.mesh.num_vertices(), 0);
  for (int f = 0; f < result.mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) referenced[result.mesh.F(f, c)] = 1;
  for (int v = 0; v < in.num_vertices(); ++v)
    if (referenced[v]) result.truth.emplace_back(v, v);
  return result;
}

PerturbOptions parse_perturb_spec(const std::string& spec) {
  PerturbOptions options;
  std::istringstream items(spec);
  std::string item;
  while (std::getline(items, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq), value = eq == std::string::npos ? "" : item.substr(eq + 1);
    std::istringstream in(value);
    bool ok = false;
    auto read = [&](auto& field) {
      ok = static_cast<bool>(in >> field) && in.peek() == std::char_traits<char>::eof();
    };
    if (key == "tunnels") read(options.tunnels);
    else if (key == "glue") read(options.glue);
    else if (key == "seed") {
      long long seed = -1;
      read(seed);
      ok = ok && seed >= 0 && seed <= std::numeric_limits<unsigned>::max();
      options.seed = static_cast<unsigned>(seed);
    } else if (key == "radius") read(options.disc_radius);
    else if (key == "ratio") read(options.min_ratio);
    else if (key == "gap") read(options.max_gap);
    else if (key == "glue_gap") read(options.glue_max_gap);
    if (!ok)
      throw InvalidInputError(fmt::format(
          "perturb spec \"{}\": bad item \"{}\" (expected tunnels=K, glue=K, seed=S, radius=R, ratio=X, gap=G or glue_gap=G)",
          spec, item));
  }
  if (options.tunnels < 0 || options.glue < 0)
    throw InvalidInputError(fmt::format("perturb spec \"{}\": counts must be >= 0", spec));
  return options;
}

std::vector<std::pair<int, int>> compose_truth(const std::vector<std::pair<int, int>>& out_to_in,
                                               const std::vector<std::pair<int, int>>& truth) {
  std::unordered_map<int, std::vector<int>> outs;
  for (const auto& [o, i] : out_to_in) outs[i].push_back(o);
  std::vector<std::pair<int, int>> composed;
  for (const auto& [i, j] : truth) {
    const auto it = outs.find(i);
    if (it == outs.end()) continue;
    for (int o : it->second) composed.emplace_back(o, j);
  }
  return composed;
}

}  // namespace reodesic
