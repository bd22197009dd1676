#pragma once
// The edge graph of a triangle mesh in compressed-row form, with Euclidean edge lengths: the domain of
// every geodesic g(.,.) in the paper (Dijkstra, Section 4.2).
#include <vector>

#include "reodesic/core/mesh.h"

namespace reodesic {

struct EdgeGraph {
  std::vector<int> offsets;    // #V + 1; neighbours of v are neighbors[offsets[v] .. offsets[v+1])
  std::vector<int> neighbors;  // each undirected edge stored twice, sorted per vertex, no duplicates
  std::vector<double> lengths; // Euclidean length of the matching edge
  // Least and greatest entry of `lengths` (set by build_edge_graph): Dijkstra's bucket queue sizes its
  // buckets by them. min_length 0 (a zero-length edge, or a graph built by hand) makes it use its heap.
  double min_length = 0;
  double max_length = 0;

  int num_vertices() const { return static_cast<int>(offsets.size()) - 1; }
  double mean_edge_length() const;  // over undirected edges
};

// Edges shared by several triangles (non-manifold) appear once; unreferenced vertices are isolated.
EdgeGraph build_edge_graph(const Mesh& mesh);

}  // namespace reodesic
