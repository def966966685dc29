#pragma once
// Register map of the simulated profile camera (simcam/genicam_xml.cpp describes it).
//
// 0x0000-0x0a00  GigE Vision bootstrap registers (identity strings, CCP, stream channel)
// 0x0100-0x030c  Aravis fake-camera registers that drive its frame loop (Width, Height,
//                PixelFormat, frame period, trigger); see <arvfakecamera.h>
// 0x1000-        pickcell registers: Scan3d, line rate, encoder, scan length, identity
// 0x2000-        block-info ring (acquisition/block_info.h), kRingSlots slots
#include <cstdint>

#include "acquisition/block_info.h"

namespace pickcell::simcam {

// Bootstrap (GigE Vision 2.0 table 41): strings the fake camera fills at construction.
constexpr uint32_t kRegVendorName = 0x48;     // 32 bytes
constexpr uint32_t kRegModelName = 0x68;      // 32 bytes
constexpr uint32_t kRegDeviceVersion = 0x88;  // 32 bytes
constexpr uint32_t kRegSerialNumber = 0xd8;   // 16 bytes

constexpr uint32_t kRegScan3dSelector = 0x1000;      // 0 = A, 1 = B, 2 = C
constexpr uint32_t kRegScan3dDistanceUnit = 0x1004;  // 0 = Millimeter
constexpr uint32_t kRegScan3dInvalidFlag = 0x1008;   // 1 = invalid data is flagged
constexpr uint32_t kRegScan3dScale = 0x1010;         // 3 doubles, indexed by selector
constexpr uint32_t kRegScan3dOffset = 0x1028;        // 3 doubles
constexpr uint32_t kRegScan3dInvalidValue = 0x1040;  // 3 doubles
constexpr uint32_t kRegLineRate = 0x1058;            // double, profiles/s
constexpr uint32_t kRegEncoderResolution = 0x1060;   // double, mm/count
constexpr uint32_t kRegStageYOrigin = 0x1068;        // double, mm
constexpr uint32_t kRegScanLength = 0x1070;          // u32 profiles per scan, 0 = whole scene
constexpr uint32_t kRegTriggerMode = 0x1074;         // u32 client's TriggerMode (0 Off, 1 On)
constexpr uint32_t kRegTriggerSource = 0x1078;       // u32 1 = Software
constexpr uint32_t kRegScanCount = 0x107c;           // u32 scans started so far
constexpr uint32_t kRegRingAddress = 0x1080;         // u32
constexpr uint32_t kRegRingSlotBytes = 0x1084;       // u32
constexpr uint32_t kRegRingSlots = 0x1088;           // u32
constexpr uint32_t kRegFirmwareVersion = 0x1100;     // 32 bytes string

constexpr uint32_t kRingAddress = 0x2000;
constexpr uint32_t kRingSlots = 6;
constexpr uint32_t kMaxProfilesPerBlock = 1024;
constexpr uint32_t kRingSlotBytes = block_info::slotBytes(kMaxProfilesPerBlock);
static_assert(kRingAddress + kRingSlots * kRingSlotBytes < 0x10000,
              "the ring must fit in the fake camera's 64 KiB register space");

// PFNC Coord3D_C16: one 16-bit range value per pixel.
constexpr uint32_t kPixelFormatCoord3dC16 = 0x011000B8;
constexpr uint32_t kPixelFormatMono16 = 0x01100007;

}  // namespace pickcell::simcam
