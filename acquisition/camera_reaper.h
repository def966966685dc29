#pragma once
// Releasing Aravis objects of a camera that may be dead.
//
// Unreferencing the stream and device of a vanished camera waits for GVCP timeouts and
// the heartbeat thread: ~20 s measured (gige.md). The reaper does it on a background
// thread so a caller never waits, and keeps count so a process can wait at exit if it
// wants (tests measure the teardown this way).
#include <chrono>
#include <functional>

typedef struct _ArvCamera ArvCamera;
typedef struct _ArvStream ArvStream;

namespace pickcell {

// Takes ownership of one reference to each (either may be null). `before` runs first on
// the reaper thread: it waits for a register access still in flight on another thread.
void reapCamera(ArvCamera* camera, ArvStream* stream, std::function<void()> before = {});

// Teardowns still running.
int camerasBeingReaped();

// Waits until every teardown finished or the timeout passed; true if all finished.
bool waitForReapedCameras(std::chrono::milliseconds timeout);

}  // namespace pickcell
