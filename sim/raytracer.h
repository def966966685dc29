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

class RayScene {
  public:
    RayScene(std::shared_ptr<RayDevice> device, const std::vector<const Mesh*>& meshes);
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

  private:
    std::shared_ptr<RayDevice> device_;
    RTCScene scene_ = nullptr;
};

}  // namespace pickcell::sim
