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

  // The same graph with its vertices renumbered in breadth-first order (set by build_edge_graph; empty
  // for a graph built by hand). Dijkstra's bucket queue runs on it: a vertex's neighbours lie near it
  // in memory, so a full run on a 60K-vertex KIDS mesh takes 11 % less (the distances are the same
  // bit for bit). `order[k]` is the vertex numbered k, `rank` the inverse.
  struct Renumbered {
    std::vector<int> order, rank, offsets, neighbors;
    std::vector<double> lengths;
  };
  Renumbered bfs;

  int num_vertices() const { return static_cast<int>(offsets.size()) - 1; }
  double mean_edge_length() const;  // over undirected edges
};

// Edges shared by several triangles (non-manifold) appear once; unreferenced vertices are isolated.
EdgeGraph build_edge_graph(const Mesh& mesh);

}  // namespace reodesic
