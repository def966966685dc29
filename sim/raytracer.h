#pragma once
// A thin owner of Embree objects: a device and static triangle scenes, one
// Embree geometry per mesh so a hit names the mesh it came from.
#include <embree3/rtcore.h>

#include <memory>
#include <vector>

#include "sim/mesh.h"

namespace pickcell::sim {

struct Hit {
    bool hit = false;
    float t = 0.0f;                   // ray parameter (mm for a unit direction)
    int mesh = -1;                    // index into the meshes the scene was built from
    Eigen::Vector3f normal{0, 0, 0};  // unit, facing the ray's origin
};

// One Embree device; scenes keep it alive. Threads come from TBB.
class RayDevice {
  public:
    RayDevice();
    ~RayDevice();
    RayDevice(const RayDevice&) = delete;
    RayDevice& operator=(const RayDevice&) = delete;
    RTCDevice get() const { return device_; }

  private:
    RTCDevice device_ = nullptr;
};

// Rays traced together in one Embree packet. Sixteen lanes fill one AVX-512
// register (two AVX2 ones); the renderer fills them with neighbouring columns
// of one profile, so the lanes stay coherent and share BVH nodes.
constexpr int kPacketSize = 16;

// What a packet's context filter does with a candidate hit on mesh g, for a
// lane whose ray id is i.
enum class RayFilter {
    kNone,       // accept every hit (no filter call)
    kExcludeId,  // reject g == i
    kOnlyId,     // reject g != i
};

class RayScene {
  public:
    // One commit of a static scene, medium build quality (binned SAH: the
    // scene is traced once, a spatial-split build does not pay). Robust mode
    // keeps rays along shared edges of adjacent triangles from slipping
    // through (the plate and box edges are axis-aligned, like the rays).
    // masks[i] is mesh i's Embree geometry mask (all bits if masks is empty):
    // a ray sees a mesh iff ray mask & geometry mask != 0. `filters` enables
    // the RayFilter forms of the packet calls.
    RayScene(std::shared_ptr<RayDevice> device, const std::vector<const Mesh*>& meshes,
             const std::vector<unsigned>& masks = {}, bool filters = true);
    ~RayScene();
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    // First hit of origin + t dir for t in (t_near, t_far); dir need not be
    // unit (t is then in units of |dir|). Thread-safe.
    Hit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_near,
                  float t_far) const;
    // As intersect(), ignoring every triangle of mesh `exclude`.
    Hit intersectExcluding(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_near,
                           float t_far, int exclude) const;
    // True if anything lies on origin + t dir, t in (t_near, t_far). Thread-safe.
    bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_near,
                  float t_far) const;

    // Packet forms, Embree's conventions: lane i is traced iff valid[i] == -1;
    // the caller fills every traced lane's ray (mask and id included; hit
    // geomID = RTC_INVALID_GEOMETRY_ID); results land in place as Embree
    // writes them (tfar, unnormalised hit Ng, geomID; tfar = -inf for an
    // occluded ray). Thread-safe.
    void intersect16(const int* valid, RTCRayHit16& rays, RayFilter filter) const;
    void occluded16(const int* valid, RTCRay16& rays, RayFilter filter) const;

  private:
    std::shared_ptr<RayDevice> device_;
    RTCScene scene_ = nullptr;
};

}  // namespace pickcell::sim
