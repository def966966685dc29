#pragma once
#include <cstddef>
#include <string>

namespace pickcell {

// FNV-1a 64 of the bytes, as 16 lower-case hex digits. Detects corrupt or
// swapped files; not a cryptographic hash.
std::string fnv1a64Hex(const void* data, std::size_t size);

}  // namespace pickcell
