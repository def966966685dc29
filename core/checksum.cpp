#include "core/checksum.h"

#include <cstdint>
#include <cstdio>

namespace pickcell {

std::string fnv1a64Hex(const void* data, std::size_t size) {
    uint64_t h = 14695981039346656037ull;  // offset basis
    const auto* p = static_cast<const uint8_t*>(data);
    for (std::size_t i = 0; i < size; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;  // FNV prime
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

}  // namespace pickcell
