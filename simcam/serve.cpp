#include "simcam/serve.h"

#include <pthread.h>

#include <csignal>
#include <memory>
#include <mutex>
#include <ostream>

#include "core/error.h"

namespace pickcell {

ScanSource recordingSource(std::vector<Recording> recordings, bool repeat) {
    if (recordings.empty()) throw Error("simulated camera: no recordings to serve");
    auto state =
        std::make_shared<std::pair<std::vector<Recording>, std::size_t>>(std::move(recordings), 0);
    return [state, repeat]() -> std::optional<Recording> {
        auto& [list, next] = *state;
        if (next == list.size()) {
            if (!repeat) return std::nullopt;
            next = 0;
        }
        return list[next++];
    };
}

int serveUntilSignal(const SimCameraParams& params, ScanSource source, std::ostream& out) {
    // Blocked before the camera's threads exist, so they inherit the mask and the signal
    // is taken only by sigwait() below.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGINT);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    int served = 0;
    {
        SimCameraServer server(params, std::move(source));
        out << "READY " << params.address << " " << params.serial << std::endl;
        int signal_number = 0;
        sigwait(&signals, &signal_number);
        served = server.scansServed();
    }
    return served;
}

}  // namespace pickcell
