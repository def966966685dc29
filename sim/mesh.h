#pragma once
// Triangle meshes: the geometry of every part the simulator renders.
//
// Vertices are in millimetres in the frame of their owner (a part's own frame
// for a library part, the world frame once transformed). Triangles are wound
// counter-clockwise seen from outside, so face normals point outwards.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace pickcell::sim {

struct Mesh {
    std::vector<Eigen::Vector3f> vertices;
    std::vector<Eigen::Vector3i> triangles;

    bool empty() const { return triangles.empty(); }
};

// Axis-aligned bounds of the vertices; an empty box for an empty mesh.
Eigen::AlignedBox3f bounds(const Mesh& mesh);

// Every vertex mapped through T (T_to_from, mm).
Mesh transformed(const Mesh& mesh, const Eigen::Isometry3d& T);

// Appends b to a (indices of b shifted past a's vertices).
void append(Mesh& a, const Mesh& b);

// Signed volume by the divergence theorem, V = 1/6 sum_t v0 . (v1 x v2);
// positive for a closed, outward-wound mesh (mm^3).
double volume(const Mesh& mesh);

// Loads a triangle mesh from PLY (ascii or binary, via PCL) or STL (ascii or
// binary). Polygons with more than three corners are fanned into triangles.
// Units are whatever the file holds (pickcell expects mm). Throws FileError
// naming the file when it cannot be read or holds no triangles.
Mesh loadMesh(const std::string& path);

}  // namespace pickcell::sim
