#pragma once
// The part library: procedural parts like the paper's (washers, pins, boxes,
// an L-bracket, a hex nut, a T-part, a symmetric and an asymmetric free-form
// part) and parts loaded from PLY/STL meshes.
//
// Every part lives in its own frame P (mm): origin at the centre of its
// bounding box, z along its main symmetry axis when it has one.
#include <map>
#include <string>
#include <vector>

#include "sim/mesh.h"

namespace pickcell::sim {

// One generator of a part's proper-rotation symmetry group, in the part frame.
// A box has three c2 generators; a washer is continuous about z plus c2 about
// x (it can be flipped). Evaluation composes the generators to decide whether
// two poses are equivalent. Mirror symmetries are not listed: a rigid motion
// cannot realise them.
struct Symmetry {
    enum class Kind { kDiscrete, kContinuous };
    Kind kind = Kind::kDiscrete;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    int order = 2;  // rotations by 360 deg / order (kDiscrete only)
};

// "none", "c2(x)", "cinf(z)" ...; the same text saveTruth() writes.
std::string toString(const std::vector<Symmetry>& symmetries);

// The rotations (part frame) of the group the discrete symmetries generate,
// the identity first; continuous ones are left out (callers treat them
// themselves). A closure, at most 200 elements.
std::vector<Eigen::Matrix3d> discreteSymmetryGroup(const std::vector<Symmetry>& symmetries);

struct PartModel {
    std::string name;
    Mesh mesh;  // closed, outward-wound, frame P, mm
    // Convex pieces whose union approximates the solid, frame P, mm: what the
    // rigid-body simulation collides (a convex hull of an L-bracket would not
    // lean like one).
    std::vector<std::vector<Eigen::Vector3f>> convex_pieces;
    std::vector<Symmetry> symmetries;  // empty: no symmetry
};

// A part from a mesh file: recentred on its bounding box, one convex hull as
// collision shape, no symmetry unless given. Throws FileError.
PartModel loadPart(const std::string& name, const std::string& path,
                   const std::vector<Symmetry>& symmetries = {});

class PartLibrary {
  public:
    // washer, pin, box, l_bracket, hex_nut, t_part, knob, blob, disc.
    static PartLibrary standard();

    void add(PartModel part);  // replaces a part of the same name
    bool contains(const std::string& name) const { return parts_.count(name) > 0; }
    const PartModel& at(const std::string& name) const;  // throws Error on an unknown name
    std::vector<std::string> names() const;

  private:
    std::map<std::string, PartModel> parts_;
};

// The procedural parts one by one (dimensions in parts.cpp).
PartModel makeWasher();
PartModel makePin();
PartModel makeBox();
PartModel makeLBracket();
PartModel makeHexNut();
PartModel makeTPart();
PartModel makeKnob();
PartModel makeBlob();
PartModel makeDisc();

// Primitive builders, exposed for tests and for user-defined parts.
// A solid of revolution about z: the closed (r, z) polygon, counter-clockwise
// in the (r, z) half-plane (r >= 0), swept through `segments` steps.
Mesh revolve(const std::vector<Eigen::Vector2d>& profile, int segments);
// A prism: the simple counter-clockwise polygon in the (x, y) plane swept
// along z from 0 to depth.
Mesh extrude(const std::vector<Eigen::Vector2d>& polygon, double depth);
// A prism with a hole: outer and inner loops with the same vertex count,
// both counter-clockwise in (x, y), swept along z from 0 to height.
Mesh extrudeRing(const std::vector<Eigen::Vector2d>& outer,
                 const std::vector<Eigen::Vector2d>& inner, double height);

}  // namespace pickcell::sim
