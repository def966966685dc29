#include "acquisition/block_info.h"

#include <cmath>

namespace pickcell {
namespace {

void put32(std::vector<uint8_t>& b, std::size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(v >> (24 - 8 * i));
}
void put64(std::vector<uint8_t>& b, std::size_t at, uint64_t v) {
    put32(b, at, static_cast<uint32_t>(v >> 32));
    put32(b, at + 4, static_cast<uint32_t>(v));
}
uint32_t get32(const uint8_t* p) {
    return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
uint64_t get64(const uint8_t* p) { return (uint64_t{get32(p)} << 32) | get32(p + 4); }

constexpr uint32_t kExhaustedBit = 0x80000000u;

}  // namespace

std::vector<uint8_t> encodeBlockInfo(const BlockInfo& info) {
    const uint32_t n = info.profiles;
    std::vector<uint8_t> b(block_info::slotBytes(n), 0);
    put32(b, 0, block_info::kMagic);
    put32(b, 4, info.frame_id);
    put32(b, 8, info.scan_id);
    put32(b, 12, info.block_index | (info.source_exhausted ? kExhaustedBit : 0));
    put32(b, 16, info.blocks_in_scan);
    put32(b, 20, info.first_profile);
    put32(b, 24, n);
    put32(b, 28, info.scan_profiles);
    const int64_t encoder_base = n ? info.encoder[0] : 0;
    // Whole nanoseconds of the first profile; the entries are microsecond offsets from it.
    const int64_t time_base_ns = n ? std::llround(info.timestamp_s[0] * 1e9) : 0;
    put64(b, 32, static_cast<uint64_t>(encoder_base));
    put64(b, 40, static_cast<uint64_t>(time_base_ns));
    for (uint32_t k = 0; k < n; ++k) {
        const std::size_t at = block_info::kHeaderBytes + block_info::kEntryBytes * k;
        put32(b, at, static_cast<uint32_t>(static_cast<int32_t>(info.encoder[k] - encoder_base)));
        const double dt_us = (info.timestamp_s[k] * 1e9 - static_cast<double>(time_base_ns)) / 1e3;
        put32(b, at + 4, static_cast<uint32_t>(std::llround(dt_us)));
    }
    return b;
}

bool decodeBlockInfo(const uint8_t* p, std::size_t size, BlockInfo* info, std::string* error) {
    if (size < block_info::kHeaderBytes || get32(p) != block_info::kMagic) {
        if (error) *error = "block info slot holds no block (bad magic)";
        return false;
    }
    BlockInfo r;
    r.frame_id = get32(p + 4);
    r.scan_id = get32(p + 8);
    const uint32_t index = get32(p + 12);
    r.block_index = index & ~kExhaustedBit;
    r.source_exhausted = (index & kExhaustedBit) != 0;
    r.blocks_in_scan = get32(p + 16);
    r.first_profile = get32(p + 20);
    r.profiles = get32(p + 24);
    r.scan_profiles = get32(p + 28);
    if (size < block_info::slotBytes(r.profiles)) {
        if (error) *error = "block info slot is shorter than its profile count";
        return false;
    }
    const int64_t encoder_base = static_cast<int64_t>(get64(p + 32));
    const int64_t time_base_ns = static_cast<int64_t>(get64(p + 40));
    r.encoder.resize(r.profiles);
    r.timestamp_s.resize(r.profiles);
    for (uint32_t k = 0; k < r.profiles; ++k) {
        const uint8_t* e = p + block_info::kHeaderBytes + block_info::kEntryBytes * k;
        r.encoder[k] = encoder_base + static_cast<int32_t>(get32(e));
        r.timestamp_s[k] = static_cast<double>(time_base_ns + int64_t{get32(e + 4)} * 1000) * 1e-9;
    }
    *info = std::move(r);
    return true;
}

}  // namespace pickcell
