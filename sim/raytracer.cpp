#include "sim/raytracer.h"

#include <limits>

#include "core/error.h"

namespace pickcell::sim {
namespace {

// Embree passes the context to its filter: a context that knows which
// geometry to ignore (the documented way to extend RTCIntersectContext).
struct ExcludingContext {
    RTCIntersectContext context;
    unsigned exclude;
};

// Packet filters: the lane's ray id names the mesh to reject or to keep.
void excludeIdFilter(const RTCFilterFunctionNArguments* args) {
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        if (RTCHitN_geomID(args->hit, args->N, i) == RTCRayN_id(args->ray, args->N, i)) {
            args->valid[i] = 0;
        }
    }
}

void onlyIdFilter(const RTCFilterFunctionNArguments* args) {
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        if (RTCHitN_geomID(args->hit, args->N, i) != RTCRayN_id(args->ray, args->N, i)) {
            args->valid[i] = 0;
        }
    }
}

// A context for a packet: coherent (neighbouring columns of one profile).
void initPacketContext(RTCIntersectContext& ctx, RayFilter filter) {
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    if (filter == RayFilter::kExcludeId) ctx.filter = excludeIdFilter;
    if (filter == RayFilter::kOnlyId) ctx.filter = onlyIdFilter;
}

void excludeFilter(const RTCFilterFunctionNArguments* args) {
    const auto* ctx = reinterpret_cast<const ExcludingContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        if (RTCHitN_geomID(args->hit, args->N, i) == ctx->exclude) args->valid[i] = 0;
    }
}

RTCRayHit makeRayHit(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_near,
                     float t_far) {
    RTCRayHit rh;
    rh.ray.org_x = origin.x();
    rh.ray.org_y = origin.y();
    rh.ray.org_z = origin.z();
    rh.ray.dir_x = dir.x();
    rh.ray.dir_y = dir.y();
    rh.ray.dir_z = dir.z();
    rh.ray.tnear = t_near;
    rh.ray.tfar = t_far;
    rh.ray.time = 0.0f;
    rh.ray.mask = std::numeric_limits<unsigned>::max();
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

Hit toHit(const RTCRayHit& rh, const Eigen::Vector3f& dir) {
    Hit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.hit = true;
    h.t = rh.ray.tfar;
    h.mesh = static_cast<int>(rh.hit.geomID);
    Eigen::Vector3f n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    n.normalize();
    h.normal = n.dot(dir) > 0 ? -n : n;
    return h;
}

}  // namespace

RayDevice::RayDevice() {
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw Error("Embree: cannot create a device");
}

RayDevice::~RayDevice() { rtcReleaseDevice(device_); }

RayScene::RayScene(std::shared_ptr<RayDevice> device, const std::vector<const Mesh*>& meshes,
                   const std::vector<unsigned>& masks, bool filters)
    : device_(std::move(device)) {
    scene_ = rtcNewScene(device_->get());
    rtcSetSceneFlags(scene_, filters
                                 ? RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION
                                 : RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        const Mesh& m = *meshes[i];
        RTCGeometry g = rtcNewGeometry(device_->get(), RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
        for (std::size_t k = 0; k < m.vertices.size(); ++k) {
            v[3 * k] = m.vertices[k].x();
            v[3 * k + 1] = m.vertices[k].y();
            v[3 * k + 2] = m.vertices[k].z();
        }
        auto* idx = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), m.triangles.size()));
        for (std::size_t k = 0; k < m.triangles.size(); ++k) {
            for (int j = 0; j < 3; ++j) idx[3 * k + j] = static_cast<unsigned>(m.triangles[k][j]);
        }
        if (!masks.empty()) rtcSetGeometryMask(g, masks[i]);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(scene_, g, static_cast<unsigned>(i));
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene_);
    if (rtcGetDeviceError(device_->get()) != RTC_ERROR_NONE) {
        throw Error("Embree: cannot build the scene");
    }
}

RayScene::~RayScene() { rtcReleaseScene(scene_); }

Hit RayScene::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_near,
                        float t_far) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = makeRayHit(origin, dir, t_near, t_far);
    rtcIntersect1(scene_, &ctx, &rh);
    return toHit(rh, dir);
}

Hit RayScene::intersectExcluding(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir,
                                 float t_near, float t_far, int exclude) const {
    ExcludingContext ctx;
    rtcInitIntersectContext(&ctx.context);
    ctx.context.filter = excludeFilter;
    ctx.exclude = static_cast<unsigned>(exclude);
    RTCRayHit rh = makeRayHit(origin, dir, t_near, t_far);
    rtcIntersect1(scene_, &ctx.context, &rh);
    return toHit(rh, dir);
}

bool RayScene::occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_near,
                        float t_far) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray;
    ray.org_x = origin.x();
    ray.org_y = origin.y();
    ray.org_z = origin.z();
    ray.dir_x = dir.x();
    ray.dir_y = dir.y();
    ray.dir_z = dir.z();
    ray.tnear = t_near;
    ray.tfar = t_far;
    ray.time = 0.0f;
    ray.mask = std::numeric_limits<unsigned>::max();
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene_, &ctx, &ray);
    return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

void RayScene::intersect16(const int* valid, RTCRayHit16& rays, RayFilter filter) const {
    RTCIntersectContext ctx;
    initPacketContext(ctx, filter);
    rtcIntersect16(valid, scene_, &ctx, &rays);
}

void RayScene::occluded16(const int* valid, RTCRay16& rays, RayFilter filter) const {
    RTCIntersectContext ctx;
    initPacketContext(ctx, filter);
    rtcOccluded16(valid, scene_, &ctx, &rays);
}

}  // namespace pickcell::sim
