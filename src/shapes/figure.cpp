// The procedural articulated figure: a coarse quad cage built by extrusion (torso box; head, arms and
// legs extruded from its faces; feet from the shins), smoothed by Catmull-Clark subdivision, split into
// triangles, then posed by smooth joint bends. Optionally a tube joins the left hand and the left hip.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include "reodesic/core/errors.h"
#include "reodesic/shapes/procedural.h"
#include "reodesic/shapes/ring_zip.h"

namespace reodesic {
namespace {

using Vec3 = Eigen::Vector3d;
using Quad = std::array<int, 4>;

enum Part : int { kTorso = 0, kHead, kArmLeft, kArmRight, kLegLeft, kLegRight, kPartCount };

// A closed quad mesh with one body part per face.
struct QuadMesh {
  std::vector<Vec3> vertices;
  std::vector<Quad> quads;
  std::vector<int> part;

  int add_vertex(const Vec3& p) {
    vertices.push_back(p);
    return static_cast<int>(vertices.size()) - 1;
  }
  Vec3 centroid(int f) const {
    Vec3 c = Vec3::Zero();
    for (int v : quads[f]) c += vertices[v];
    return c / 4.0;
  }
  Vec3 normal(int f) const {
    const Quad& q = quads[f];
    return (vertices[q[2]] - vertices[q[0]]).cross(vertices[q[3]] - vertices[q[1]]).normalized();
  }

  // Adds quad a-b-c-d, reversed if needed so that its normal points along `outward`.
  void add_quad(Quad q, const Vec3& outward, int p) {
    const Vec3 n = (vertices[q[2]] - vertices[q[0]]).cross(vertices[q[3]] - vertices[q[1]]);
    if (n.dot(outward) < 0) std::swap(q[1], q[3]);
    quads.push_back(q);
    part.push_back(p);
  }

  // Extrudes face f: its four corners are copied, moved by `shift` and scaled per world axis about the
  // moved centroid; f becomes the cap and four side quads join old and new corners. Orientation stays
  // consistent: each side quad traverses the old edge as f did (f's neighbour traverses it the other
  // way). Returns the side quads, in the order of f's edges.
  std::array<int, 4> extrude(int f, const Vec3& shift, const Vec3& scale, int p) {
    const Quad old = quads[f];
    const Vec3 c = centroid(f);
    Quad fresh{};
    for (int i = 0; i < 4; ++i)
      fresh[i] = add_vertex(c + shift + (vertices[old[i]] - c).cwiseProduct(scale));
    quads[f] = fresh;
    part[f] = p;
    std::array<int, 4> sides{};
    for (int i = 0; i < 4; ++i) {
      const int j = (i + 1) % 4;
      quads.push_back({old[i], old[j], fresh[j], fresh[i]});
      part.push_back(p);
      sides[i] = static_cast<int>(quads.size()) - 1;
    }
    return sides;
  }

  // The side quad of an extrusion whose normal is closest to `direction`.
  int side_towards(const std::array<int, 4>& sides, const Vec3& direction) const {
    int best = sides[0];
    for (int s : sides)
      if (normal(s).dot(direction) > normal(best).dot(direction)) best = s;
    return best;
  }
};

struct Step {
  Vec3 shift, scale;
};

// Torso box: 3 cells wide (x), 1 deep (y), 3 tall (z); head, arms and legs extruded from its faces.
QuadMesh build_cage() {
  QuadMesh m;
  const std::array<double, 4> xs{-0.17, -0.05, 0.05, 0.17};
  const std::array<double, 2> ys{-0.1, 0.1};
  const std::array<double, 4> zs{0.9, 1.1, 1.3, 1.45};
  int id[4][2][4];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 4; ++k) id[i][j][k] = m.add_vertex(Vec3(xs[i], ys[j], zs[k]));
  const Vec3 center(0, 0, 1.175);
  auto add = [&](Quad q) {
    Vec3 c = Vec3::Zero();
    for (int v : q) c += m.vertices[v];
    m.add_quad(q, c / 4.0 - center, kTorso);
    return static_cast<int>(m.quads.size()) - 1;
  };
  for (int j = 0; j < 2; ++j)  // back and front
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) add({id[i][j][k], id[i + 1][j][k], id[i + 1][j][k + 1], id[i][j][k + 1]});
  int side[2][3];
  for (int s = 0; s < 2; ++s)  // right (x < 0) and left sides
    for (int k = 0; k < 3; ++k) {
      const int i = s == 0 ? 0 : 3;
      side[s][k] = add({id[i][0][k], id[i][1][k], id[i][1][k + 1], id[i][0][k + 1]});
    }
  int top[3], bottom[3];
  for (int i = 0; i < 3; ++i) {
    top[i] = add({id[i][0][3], id[i + 1][0][3], id[i + 1][1][3], id[i][1][3]});
    bottom[i] = add({id[i][0][0], id[i + 1][0][0], id[i + 1][1][0], id[i][1][0]});
  }

  auto chain = [&](int face, const std::vector<Step>& steps, int p) {
    std::array<int, 4> sides{};
    for (const Step& s : steps) sides = m.extrude(face, s.shift, s.scale, p);
    return sides;
  };
  // Head: neck, skull, crown.
  chain(top[1], {{{0, 0, 0.06}, {0.8, 0.8, 1}},
                 {{0, 0.01, 0.06}, {1.7, 1.3, 1}},
                 {{0, 0, 0.15}, {1.05, 1.05, 1}},
                 {{0, 0, 0.06}, {0.6, 0.6, 1}}},
        kHead);
  // Arms along +-x from the top side cells: shoulder, upper arm, elbow, forearm, wrist, palm, hand tip.
  for (int s = 0; s < 2; ++s) {
    const double dir = s == 0 ? -1.0 : 1.0;
    chain(side[s][2], {{{dir * 0.05, 0, 0}, {1, 0.6, 0.8}},
                       {{dir * 0.14, 0, 0}, {1, 0.85, 0.85}},
                       {{dir * 0.13, 0, 0}, {1, 0.85, 0.85}},
                       {{dir * 0.12, 0, 0}, {1, 0.95, 0.95}},
                       {{dir * 0.11, 0, 0}, {1, 0.8, 0.7}},
                       {{dir * 0.08, 0, 0}, {1, 1.5, 0.7}},
                       {{dir * 0.07, 0, 0}, {1, 0.7, 0.8}}},
          s == 0 ? kArmRight : kArmLeft);
  }
  // Legs down from the outer bottom cells: hip, thigh, knee, calf, ankle, heel; then the foot forward
  // (+y) from the front side of the last segment.
  for (int s = 0; s < 2; ++s) {
    const double dir = s == 0 ? -1.0 : 1.0;
    const int p = s == 0 ? kLegRight : kLegLeft;
    const auto sides = chain(bottom[s == 0 ? 0 : 2],
                             {{{dir * 0.005, 0, -0.06}, {1.1, 0.7, 1}},
                              {{0, 0, -0.18}, {0.9, 0.9, 1}},
                              {{0, 0, -0.16}, {0.85, 0.85, 1}},
                              {{0, 0, -0.16}, {1.0, 1.05, 1}},
                              {{0, 0, -0.2}, {0.7, 0.65, 1}},
                              {{0, -0.01, -0.08}, {1.1, 1.2, 1}}},
                             p);
    const int front = m.side_towards(sides, Vec3(0, 1, 0));
    chain(front, {{{0, 0.08, -0.01}, {1, 1, 0.8}}, {{0, 0.07, -0.01}, {0.9, 1, 0.6}}}, p);
  }
  return m;
}

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

// One Catmull-Clark step on a closed quad mesh. Original vertices keep their indices, then come the
// edge points, then the face points; child quads keep the parent's orientation and part.
QuadMesh catmull_clark(const QuadMesh& m) {
  const int nv = static_cast<int>(m.vertices.size());
  const int nf = static_cast<int>(m.quads.size());
  std::unordered_map<std::uint64_t, int> edge_index;
  std::vector<std::array<int, 2>> edge_vertices, edge_faces;
  std::vector<std::array<int, 4>> face_edges(nf);
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 4; ++i) {
      const int a = m.quads[f][i], b = m.quads[f][(i + 1) % 4];
      const auto [it, inserted] = edge_index.try_emplace(edge_key(a, b), static_cast<int>(edge_vertices.size()));
      if (inserted) {
        edge_vertices.push_back({a, b});
        edge_faces.push_back({f, -1});
      } else {
        if (edge_faces[it->second][1] != -1) throw std::logic_error("figure cage: non-manifold edge");
        edge_faces[it->second][1] = f;
      }
      face_edges[f][i] = it->second;
    }
  const int ne = static_cast<int>(edge_vertices.size());
  std::vector<Vec3> face_point(nf);
  for (int f = 0; f < nf; ++f) face_point[f] = m.centroid(f);

  QuadMesh out;
  out.vertices.resize(nv + ne + nf);
  std::vector<Vec3> face_sum(nv, Vec3::Zero()), mid_sum(nv, Vec3::Zero());
  std::vector<int> valence(nv, 0), face_count(nv, 0);
  for (int e = 0; e < ne; ++e) {
    const auto [a, b] = edge_vertices[e];
    const auto [f0, f1] = edge_faces[e];
    if (f1 < 0) throw std::logic_error("figure cage: boundary edge");
    out.vertices[nv + e] = (m.vertices[a] + m.vertices[b] + face_point[f0] + face_point[f1]) / 4.0;
    const Vec3 mid = (m.vertices[a] + m.vertices[b]) / 2.0;
    mid_sum[a] += mid;
    mid_sum[b] += mid;
    ++valence[a];
    ++valence[b];
  }
  for (int f = 0; f < nf; ++f)
    for (int v : m.quads[f]) {
      face_sum[v] += face_point[f];
      ++face_count[v];
    }
  for (int v = 0; v < nv; ++v) {
    const double n = valence[v];
    out.vertices[v] = (face_sum[v] / face_count[v] + 2.0 * mid_sum[v] / n + (n - 3.0) * m.vertices[v]) / n;
  }
  for (int f = 0; f < nf; ++f) out.vertices[nv + ne + f] = face_point[f];

  out.quads.reserve(4 * nf);
  out.part.reserve(4 * nf);
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 4; ++i) {
      const int prev = (i + 3) % 4;
      out.quads.push_back({m.quads[f][i], nv + face_edges[f][i], nv + ne + f, nv + face_edges[f][prev]});
      out.part.push_back(m.part[f]);
    }
  return out;
}

// Each quad becomes four triangles around an appended centre vertex (better shaped than two).
Mesh triangulate(const QuadMesh& m, std::vector<int>* face_part) {
  const int nv = static_cast<int>(m.vertices.size());
  const int nq = static_cast<int>(m.quads.size());
  Mesh mesh;
  mesh.V.resize(nv + nq, 3);
  for (int v = 0; v < nv; ++v) mesh.V.row(v) = m.vertices[v].transpose();
  mesh.F.resize(4 * nq, 3);
  face_part->resize(4 * nq);
  for (int q = 0; q < nq; ++q) {
    const int c = nv + q;
    mesh.V.row(c) = m.centroid(q).transpose();
    for (int i = 0; i < 4; ++i) {
      mesh.F.row(4 * q + i) << m.quads[q][i], m.quads[q][(i + 1) % 4], c;
      (*face_part)[4 * q + i] = m.part[q];
    }
  }
  return mesh;
}

// A smooth bend of a limb: over the zone [start, start + width] of the rest axis the axis follows a
// circular arc turning by `angle` from `axis` towards `towards`; beyond the zone the limb moves
// rigidly. Cross-sections stay rigid, so only the skin over the zone stretches (outside of the bend)
// or shrinks (inside), by at most radius / (width / angle).
struct Joint {
  double start = 0, width = 0.1, angle = 0;  // along the rest axis, from the limb origin; radians
  Vec3 towards;                               // unit, perpendicular to the limb axis
};

struct Limb {
  int part = kTorso;
  Vec3 origin, axis;          // rest axis of the (straight) limb
  std::vector<Joint> joints;  // proximal to distal
};

// The pose-1 joint angles (degrees) and bend directions. Proximal zones start where the limb leaves
// the torso (place_proximal_joints); distal zones are centred on the elbow and knee rings of the cage.
// Wider zones spread the skin's stretch thinner (at most limb radius * angle / width).
constexpr double kZoneWidth = 0.16;
std::vector<Limb> limbs_for_pose(double pose) {
  const double deg = std::numbers::pi / 180.0 * pose;
  const Vec3 up(0, 0, 1), front(0, 1, 0);
  auto joint = [](double center, double angle, const Vec3& towards) {
    return Joint{center - kZoneWidth / 2, kZoneWidth, angle, towards.normalized()};
  };
  std::vector<Limb> limbs;
  // Left arm: down at the shoulder and bent at the elbow in the same plane, so the hand comes close to
  // the hip (about 0.036 away): the place of the tunnel.
  limbs.push_back({kArmLeft, Vec3(0.17, 0, 1.375), Vec3(1, 0, 0), {joint(0, 62 * deg, -up), joint(0.33, 57 * deg, -up)}});
  // Right arm: forward and a little down at the shoulder, forward at the elbow.
  limbs.push_back({kArmRight, Vec3(-0.17, 0, 1.375), Vec3(-1, 0, 0),
                   {joint(0, 45 * deg, Vec3(0, 0.8, -0.6)), joint(0.33, 50 * deg, front)}});
  // Left leg: thigh forward at the hip, shank back at the knee.
  limbs.push_back({kLegLeft, Vec3(0.115, 0, 0.9), -up, {joint(0, 35 * deg, front), joint(0.39, 55 * deg, -front)}});
  // Right leg: thigh a little back, knee slightly bent.
  limbs.push_back({kLegRight, Vec3(-0.115, 0, 0.9), -up, {joint(0, 12 * deg, -front), joint(0.39, 25 * deg, -front)}});
  return limbs;
}

// Part of each vertex: the limb of any incident face, else torso or head.
std::vector<int> vertex_parts(const Mesh& mesh, const std::vector<int>& face_part) {
  std::vector<int> part(mesh.num_vertices(), kTorso);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      // Limbs outrank the head, the head outranks the torso; no vertex touches two limbs.
      int& p = part[mesh.F(f, c)];
      p = std::max(p, face_part[f]);
    }
  return part;
}

// Moves the proximal joint of each limb so that its zone starts at or beyond every vertex where the
// limb meets the torso: those vertices then do not move, and the articulation is continuous.
void place_proximal_joints(std::vector<Limb>& limbs, const Mesh& rest, const std::vector<int>& face_part,
                           const std::vector<int>& part) {
  for (Limb& limb : limbs) {
    double boundary = -1e9;
    for (int f = 0; f < rest.num_faces(); ++f) {
      if (face_part[f] == limb.part) continue;
      for (int c = 0; c < 3; ++c) {
        const int v = rest.F(f, c);
        if (part[v] == limb.part) boundary = std::max(boundary, (rest.V.row(v).transpose() - limb.origin).dot(limb.axis));
      }
    }
    limb.joints.front().start = std::max(limb.joints.front().start, boundary);
  }
}

Vec3 bend(const Joint& j, const Vec3& limb_origin, const Vec3& axis, double rest_s, const Vec3& p) {
  const double s = rest_s - j.start;
  if (s <= 0 || j.angle == 0) return p;
  const double u = std::min(s, j.width);
  const double phi = j.angle * u / j.width;
  const double radius = j.width / j.angle;
  const Vec3 zone_start = limb_origin + j.start * axis;
  const Eigen::AngleAxisd rotation(phi, axis.cross(j.towards).normalized());
  return zone_start + radius * std::sin(phi) * axis + radius * (1 - std::cos(phi)) * j.towards +
         rotation * (p - zone_start - u * axis);
}

// Applies each limb's joints distal first, all measured in rest coordinates: a proximal bend moves the
// already bent distal part rigidly.
Eigen::MatrixXd pose_vertices(const Mesh& rest, const std::vector<int>& part, const std::vector<Limb>& limbs) {
  Eigen::MatrixXd V = rest.V;
  for (int v = 0; v < rest.num_vertices(); ++v)
    for (const Limb& limb : limbs) {
      if (part[v] != limb.part) continue;
      const Vec3 r = rest.V.row(v).transpose();
      const double s = (r - limb.origin).dot(limb.axis);
      Vec3 p = r;
      for (auto j = limb.joints.rbegin(); j != limb.joints.rend(); ++j) p = bend(*j, limb.origin, limb.axis, s, p);
      V.row(v) = p.transpose();
    }
  return V;
}

// ---- The tunnel --------------------------------------------------------------------------------

std::vector<std::vector<int>> vertex_faces(const Mesh& mesh) {
  std::vector<std::vector<int>> vf(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) vf[mesh.F(f, c)].push_back(f);
  return vf;
}

Vec3 vertex_normal(const Mesh& mesh, const Eigen::MatrixXd& V, const std::vector<std::vector<int>>& vf, int v) {
  Vec3 n = Vec3::Zero();
  for (int f : vf[v]) {
    const Vec3 a = V.row(mesh.F(f, 0)), b = V.row(mesh.F(f, 1)), c = V.row(mesh.F(f, 2));
    n += (b - a).cross(c - a);
  }
  return n.normalized();
}

// Faces within `rings` face rings of `center`, and their boundary loop in the faces' orientation.
// Throws std::logic_error when that region is not a disc with one simple boundary loop.
struct Disc {
  std::vector<int> faces;
  std::vector<int> loop;  // boundary vertices in the order the disc's faces traverse them
};

Disc grow_disc(const Mesh& mesh, const std::vector<std::vector<int>>& vf, int center, int rings) {
  std::vector<char> in_face(mesh.num_faces(), 0), in_vertex(mesh.num_vertices(), 0);
  std::vector<int> frontier{center};
  in_vertex[center] = 1;
  Disc disc;
  for (int r = 0; r < rings; ++r) {
    std::vector<int> next;
    for (int v : frontier)
      for (int f : vf[v]) {
        if (in_face[f]) continue;
        in_face[f] = 1;
        disc.faces.push_back(f);
        for (int c = 0; c < 3; ++c) {
          const int w = mesh.F(f, c);
          if (!in_vertex[w]) {
            in_vertex[w] = 1;
            next.push_back(w);
          }
        }
      }
    frontier = std::move(next);
  }
  std::map<std::pair<int, int>, int> half_edges;
  for (int f : disc.faces)
    for (int c = 0; c < 3; ++c) half_edges[{mesh.F(f, c), mesh.F(f, (c + 1) % 3)}] = 1;
  std::unordered_map<int, int> next_on_loop;
  for (const auto& [edge, unused] : half_edges)
    if (!half_edges.count({edge.second, edge.first})) {
      if (!next_on_loop.emplace(edge.first, edge.second).second)
        throw std::logic_error("figure tunnel: disc boundary is not a simple loop");
    }
  if (next_on_loop.empty()) throw std::logic_error("figure tunnel: disc has no boundary");
  int v = next_on_loop.begin()->first;
  // Start the loop at its smallest vertex, for a deterministic order.
  for (const auto& [from, to] : next_on_loop) v = std::min(v, from);
  const int first = v;
  do {
    disc.loop.push_back(v);
    const auto it = next_on_loop.find(v);
    if (it == next_on_loop.end() || disc.loop.size() > next_on_loop.size())
      throw std::logic_error("figure tunnel: disc boundary is not a simple loop");
    v = it->second;
  } while (v != first);
  if (disc.loop.size() != next_on_loop.size())
    throw std::logic_error("figure tunnel: disc boundary has several loops");
  // A disc: V - E + F = 1.
  const int faces = static_cast<int>(disc.faces.size());
  const int edges = (3 * faces + static_cast<int>(disc.loop.size())) / 2;
  int vertices = 0;
  for (char c : in_vertex) vertices += c;
  if (vertices - edges + faces != 1) throw std::logic_error("figure tunnel: removed region is not a disc");
  return disc;
}

// Arc-length fractions along a closed loop, starting at 0 for loop[0].
std::vector<double> loop_fractions(const Eigen::MatrixXd& P) {
  const int n = static_cast<int>(P.rows());
  std::vector<double> t(n + 1, 0.0);
  for (int i = 0; i < n; ++i) t[i + 1] = t[i] + (P.row((i + 1) % n) - P.row(i)).norm();
  for (double& x : t) x /= t[n];
  return t;
}

Vec3 loop_point(const Eigen::MatrixXd& P, const std::vector<double>& t, double s) {
  const int n = static_cast<int>(P.rows());
  int i = static_cast<int>(std::upper_bound(t.begin(), t.end(), s) - t.begin()) - 1;
  i = std::clamp(i, 0, n - 1);
  const double span = t[i + 1] - t[i];
  const double w = span > 0 ? (s - t[i]) / span : 0.0;
  return (1 - w) * P.row(i).transpose() + w * P.row((i + 1) % n).transpose();
}

// The combinatorial part of the tunnel, fixed in the bent pose so that it is the same in every pose.
struct TunnelPlan {
  Disc hand, hip;
  std::vector<int> hip_loop;  // the hip loop reversed (the orientation of the remaining surface) and
                              // rotated to line up with the hand loop
  std::vector<double> hand_t, hip_t;  // arc-length fractions along the loops (decide the zipping)
  int rings = 1;              // intermediate rings of the tube
};

TunnelPlan plan_tunnel(const Mesh& bent, const std::vector<int>& part, const Eigen::MatrixXd& rest_V) {
  // Closest pair between the left hand (beyond the wrist) and the left hip region (torso or left leg),
  // facing each other.
  const auto vf = vertex_faces(bent);
  std::vector<Vec3> normals(bent.num_vertices());
  for (int v = 0; v < bent.num_vertices(); ++v) normals[v] = vertex_normal(bent, bent.V, vf, v);
  double best = std::numeric_limits<double>::infinity();
  int hand = -1, hip = -1;
  for (int a = 0; a < bent.num_vertices(); ++a) {
    if (part[a] != kArmLeft || rest_V(a, 0) < 0.72) continue;
    const Vec3 pa = bent.V.row(a).transpose(), na = normals[a];
    for (int b = 0; b < bent.num_vertices(); ++b) {
      if ((part[b] != kTorso && part[b] != kLegLeft) || rest_V(b, 0) < 0.05 || rest_V(b, 2) > 1.1) continue;
      const Vec3 pb = bent.V.row(b).transpose(), nb = normals[b];
      const Vec3 d = pb - pa;
      if (na.dot(d) <= 0 || nb.dot(-d) <= 0) continue;  // must face each other
      const double dist = d.norm();
      if (dist < best) {
        best = dist;
        hand = a;
        hip = b;
      }
    }
  }
  if (hand < 0) throw std::logic_error("figure tunnel: no facing hand and hip vertices");
  // Discs of about the same radius on both sides (the hip is meshed coarser than the hand).
  auto disc_of_radius = [&](int center) {
    constexpr double kRadius = 0.018;
    Disc disc;
    for (int rings = 1; rings <= 8; ++rings) {
      disc = grow_disc(bent, vf, center, rings);
      double radius = 0;
      for (int v : disc.loop) radius = std::max(radius, (bent.V.row(v) - bent.V.row(center)).norm());
      if (radius >= kRadius) break;
    }
    return disc;
  };
  TunnelPlan plan;
  plan.hand = disc_of_radius(hand);
  plan.hip = disc_of_radius(hip);

  // Hip loop in the orientation of the remaining surface, started where it best lines up with the hand
  // loop (offsets from the loop centroids compared at equal arc-length fractions).
  std::vector<int> hip_loop(plan.hip.loop.rbegin(), plan.hip.loop.rend());
  auto loop_matrix = [&](const std::vector<int>& loop) {
    Eigen::MatrixXd P(loop.size(), 3);
    for (std::size_t i = 0; i < loop.size(); ++i) P.row(i) = bent.V.row(loop[i]);
    return P;
  };
  const Eigen::MatrixXd A = loop_matrix(plan.hand.loop);
  const Eigen::RowVector3d ca = A.colwise().mean();
  const int m = static_cast<int>(hip_loop.size());
  double best_cost = std::numeric_limits<double>::infinity();
  int best_shift = 0;
  for (int shift = 0; shift < m; ++shift) {
    std::vector<int> rotated(m);
    for (int j = 0; j < m; ++j) rotated[j] = hip_loop[(j + shift) % m];
    const Eigen::MatrixXd B = loop_matrix(rotated);
    const Eigen::RowVector3d cb = B.colwise().mean();
    const auto tb = loop_fractions(B);
    const auto ta = loop_fractions(A);
    double cost = 0;
    for (int i = 0; i < A.rows(); ++i)
      cost += ((A.row(i) - ca).transpose() - (loop_point(B, tb, ta[i]) - cb.transpose())).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best_shift = shift;
    }
  }
  for (int j = 0; j < m; ++j) plan.hip_loop.push_back(hip_loop[(j + best_shift) % m]);
  plan.hand_t = loop_fractions(A);
  plan.hip_t = loop_fractions(loop_matrix(plan.hip_loop));

  double edge = 0;
  for (int i = 0; i < A.rows(); ++i) edge += (A.row((i + 1) % A.rows()) - A.row(i)).norm();
  edge /= static_cast<double>(A.rows());
  const double gap = (bent.V.row(hand) - bent.V.row(hip)).norm();
  plan.rings = std::max(1, static_cast<int>(std::lround(gap / edge)) - 1);
  return plan;
}

// Removes the two discs' faces and appends the tube (vertices after the originals).
Mesh add_tunnel(const Mesh& posed, const TunnelPlan& plan) {
  const auto vf = vertex_faces(posed);
  auto loop_matrix = [&](const std::vector<int>& loop) {
    Eigen::MatrixXd P(loop.size(), 3);
    for (std::size_t i = 0; i < loop.size(); ++i) P.row(i) = posed.V.row(loop[i]);
    return P;
  };
  const Eigen::MatrixXd A = loop_matrix(plan.hand.loop), B = loop_matrix(plan.hip_loop);
  const Vec3 ca = A.colwise().mean().transpose(), cb = B.colwise().mean().transpose();
  Vec3 na = Vec3::Zero(), nb = Vec3::Zero();
  for (int v : plan.hand.loop) na += vertex_normal(posed, posed.V, vf, v);
  for (int v : plan.hip.loop) nb += vertex_normal(posed, posed.V, vf, v);
  na.normalize();
  nb.normalize();
  const std::vector<double>& ta = plan.hand_t;
  const std::vector<double>& tb = plan.hip_t;
  const int n = static_cast<int>(A.rows());

  // Tube axis: a cubic Hermite curve leaving the hand along its normal and entering the hip along its
  // inward normal; ring offsets blend from the hand loop's to the hip loop's.
  const double length = (cb - ca).norm();
  auto axis_point = [&](double t) {
    const double h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t;
    const double h01 = -2 * t * t * t + 3 * t * t, h11 = t * t * t - t * t;
    return Vec3(h00 * ca + h10 * length * na + h01 * cb - h11 * length * nb);
  };
  const int rings = plan.rings;
  const int base = posed.num_vertices();
  Eigen::MatrixXd V(base + rings * n, 3);
  V.topRows(base) = posed.V;
  for (int r = 0; r < rings; ++r) {
    const double t = (r + 1.0) / (rings + 1.0);
    const double s = t * t * (3 - 2 * t);
    const Vec3 c = axis_point(t);
    for (int i = 0; i < n; ++i) {
      const Vec3 offset = (1 - s) * (A.row(i).transpose() - ca) + s * (loop_point(B, tb, ta[i]) - cb);
      V.row(base + r * n + i) = (c + offset).transpose();
    }
  }

  std::vector<char> removed(posed.num_faces(), 0);
  for (int f : plan.hand.faces) removed[f] = 1;
  for (int f : plan.hip.faces) removed[f] = 1;
  std::vector<std::array<int, 3>> faces;
  for (int f = 0; f < posed.num_faces(); ++f)
    if (!removed[f]) faces.push_back({posed.F(f, 0), posed.F(f, 1), posed.F(f, 2)});

  std::vector<int> previous = plan.hand.loop;
  std::vector<double> t_previous = ta;
  for (int r = 0; r < rings; ++r) {
    std::vector<int> ring(n);
    for (int i = 0; i < n; ++i) ring[i] = base + r * n + i;
    zip_rings(previous, t_previous, ring, ta, faces);
    previous = std::move(ring);
    t_previous = ta;
  }
  zip_rings(previous, t_previous, plan.hip_loop, tb, faces);

  Mesh out;
  out.V = std::move(V);
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) out.F.row(f) << faces[f][0], faces[f][1], faces[f][2];
  return out;
}

}  // namespace

Mesh articulated_figure(const FigureOptions& options) {
  if (options.resolution < 0 || options.resolution > 4)
    throw InvalidInputError(fmt::format("articulated_figure: resolution must be in [0, 4], got {}", options.resolution));
  if (!std::isfinite(options.pose))
    throw InvalidInputError("articulated_figure: pose must be finite");
  QuadMesh cage = build_cage();
  for (int level = 0; level < options.resolution; ++level) cage = catmull_clark(cage);
  std::vector<int> face_part;
  const Mesh rest = triangulate(cage, &face_part);
  const std::vector<int> part = vertex_parts(rest, face_part);

  auto posed = [&](double pose) {
    std::vector<Limb> limbs = limbs_for_pose(pose);
    place_proximal_joints(limbs, rest, face_part, part);
    Mesh mesh = rest;
    mesh.V = pose_vertices(rest, part, limbs);
    return mesh;
  };
  Mesh mesh = posed(options.pose);
  if (!options.tunnel) return mesh;
  const TunnelPlan plan = plan_tunnel(options.pose == 1.0 ? mesh : posed(1.0), part, rest.V);
  return add_tunnel(mesh, plan);
}

std::vector<int> referenced_vertices(const Mesh& mesh) {
  std::vector<char> used(mesh.num_vertices(), 0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) used[mesh.F(f, c)] = 1;
  std::vector<int> out;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (used[v]) out.push_back(v);
  return out;
}

}  // namespace reodesic
