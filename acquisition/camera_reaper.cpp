#include "acquisition/camera_reaper.h"

#include <arv.h>

#include <condition_variable>
#include <mutex>
#include <thread>

namespace pickcell {
namespace {

// Process-wide by nature: teardowns outlive the ProfileCamera that started them.
struct Reaper {
    std::mutex mutex;
    std::condition_variable done;
    int running = 0;
};

Reaper& reaper() {
    static Reaper* r = new Reaper;  // never destroyed: detached threads may still use it
    return *r;
}

}  // namespace

void reapCamera(ArvCamera* camera, ArvStream* stream, std::function<void()> before) {
    if (!camera && !stream) return;
    Reaper& r = reaper();
    {
        std::lock_guard<std::mutex> lock(r.mutex);
        ++r.running;
    }
    std::thread([camera, stream, before = std::move(before), &r] {
        if (before) before();
        if (stream) g_object_unref(stream);  // joins the stream thread
        if (camera) g_object_unref(camera);  // leaves control, joins the heartbeat thread
        std::lock_guard<std::mutex> lock(r.mutex);
        --r.running;
        r.done.notify_all();
    }).detach();
}

int camerasBeingReaped() {
    Reaper& r = reaper();
    std::lock_guard<std::mutex> lock(r.mutex);
    return r.running;
}

bool waitForReapedCameras(std::chrono::milliseconds timeout) {
    Reaper& r = reaper();
    std::unique_lock<std::mutex> lock(r.mutex);
    return r.done.wait_for(lock, timeout, [&r] { return r.running == 0; });
}

}  // namespace pickcell
