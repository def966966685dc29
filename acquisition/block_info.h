#pragma once
// Per-block metadata of a profile camera: the substitute for Ranger3 chunk data.
//
// A Ranger3 appends, to every block, per-profile encoder counts and timestamps as chunk
// data. The GigE Vision fake camera cannot send chunks, so the server writes the same
// information into a ring of slots in its register space, one slot per block, slot index
// = frame id % slot count; the client reads the slot after each block arrives and checks
// that the slot's frame id is the block's (a slot overwritten before it was read is a lost
// block, never silently wrong data). A slot spans several GVCP READMEMs, so the server
// writes the header before the entries and the client reads the header again after the
// entries: an unchanged frame id proves the read was not torn. Big-endian like every
// GigE Vision register.
//
// Slot layout (kHeaderBytes, then `profiles` entries of kEntryBytes):
//   u32 magic, u32 frame_id, u32 scan_id, u32 block_index, u32 blocks_in_scan,
//   u32 first_profile, u32 profiles, u32 scan_profiles, i64 encoder_base, u64 time_base_ns,
//   u64 reserved;  entry: i32 encoder - encoder_base, u32 (t - time_base) in microseconds.
// profiles == 0 with scan_id == 0 marks an idle block (no scan: before a trigger, or the
// scene source is exhausted when `exhausted` is set in block_index's top bit).
#include <cstdint>
#include <string>
#include <vector>

namespace pickcell {

struct BlockInfo {
    uint32_t frame_id = 0;     // GigE Vision block id (16 bit on the wire)
    uint32_t scan_id = 0;      // 1, 2, ... ; 0 = idle block
    uint32_t block_index = 0;  // index of this block within its scan
    uint32_t blocks_in_scan = 0;
    uint32_t first_profile = 0;       // scan row of the block's first profile
    uint32_t profiles = 0;            // valid profiles in this block (the last block may be short)
    uint32_t scan_profiles = 0;       // profiles of the whole scan
    bool source_exhausted = false;    // idle because the camera has no more scans to serve
    std::vector<int64_t> encoder;     // one per profile, counts
    std::vector<double> timestamp_s;  // one per profile, camera time, 1 us resolution

    bool idle() const { return scan_id == 0; }
};

namespace block_info {
constexpr uint32_t kMagic = 0x50434249;  // "PCBI"
constexpr uint32_t kHeaderBytes = 56;
constexpr uint32_t kEntryBytes = 8;
constexpr uint32_t slotBytes(uint32_t max_profiles) {
    return kHeaderBytes + kEntryBytes * max_profiles;
}
}  // namespace block_info

// Serialises into a slot image (kHeaderBytes + kEntryBytes * profiles bytes).
std::vector<uint8_t> encodeBlockInfo(const BlockInfo& info);

// Parses a slot image; false with a reason if it is not a valid slot.
bool decodeBlockInfo(const uint8_t* data, std::size_t size, BlockInfo* info, std::string* error);

}  // namespace pickcell
