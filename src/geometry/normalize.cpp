// Unit-area normalisation (METHOD-NOTES "Scale").
#include "reodesic/geometry/normalize.h"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "reodesic/core/errors.h"

namespace reodesic {

namespace {

void check_faces(const Mesh& mesh, const char* what) {
  if (mesh.V.cols() != 3 || mesh.F.cols() != 3)
    throw InvalidInputError(std::string(what) + ": V and F must have 3 columns");
  const int n = mesh.num_vertices();
  if (mesh.F.size() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= n))
    throw InvalidInputError(std::string(what) + ": face index out of range");
}

}  // namespace

double surface_area(const Mesh& mesh) {
  check_faces(mesh, "surface_area");
  double area = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0));
    const Eigen::RowVector3d e1 = mesh.V.row(mesh.F(f, 1)) - a;
    const Eigen::RowVector3d e2 = mesh.V.row(mesh.F(f, 2)) - a;
    area += 0.5 * e1.cross(e2).norm();
  }
  return area;
}

NormalizedMesh normalize_unit_area(const Mesh& mesh) {
  check_faces(mesh, "normalize_unit_area");
  // Area-weighted centroid: the centroid of the surface as a continuum, so that it does not move with
  // the sampling density (a vertex mean would).
  double area = 0.0;
  Eigen::RowVector3d weighted = Eigen::RowVector3d::Zero();
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0));
    const Eigen::RowVector3d b = mesh.V.row(mesh.F(f, 1));
    const Eigen::RowVector3d c = mesh.V.row(mesh.F(f, 2));
    const double af = 0.5 * (b - a).cross(c - a).norm();
    area += af;
    weighted += af * (a + b + c) / 3.0;
  }
  if (mesh.num_faces() == 0) throw InvalidInputError("the mesh has no faces");
  if (!std::isfinite(area) || !weighted.allFinite())
    throw InvalidInputError("the surface area is not finite (a non-finite coordinate, or coordinates too large)");
  if (!(area > 0.0))
    throw InvalidInputError("the surface has no area (all " + std::to_string(mesh.num_faces()) +
                            " faces are degenerate)");

  NormalizedMesh out;
  out.centroid = weighted / area;
  // Areas scale with the square of lengths, so dividing lengths by sqrt(area) gives unit area.
  out.scale = std::sqrt(area);
  out.mesh.F = mesh.F;
  out.mesh.V = (mesh.V.rowwise() - out.centroid) / out.scale;
  return out;
}

}  // namespace reodesic
