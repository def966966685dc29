#pragma once
// The GenICam description of the simulated profile camera: SFNC 3D features of a
// Ranger3-class device mapped onto the register map of simcam/register_map.h.
#include <string>

namespace pickcell::simcam {

// offer_coord3d = false describes a 2D camera (Mono16 only), for wrong-camera tests.
std::string genicamXml(bool offer_coord3d);

}  // namespace pickcell::simcam
