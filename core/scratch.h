#pragma once
// Why the segmentation stages keep their map-sized working arrays (masks,
// union-find parents, labels, owners) in thread_local buffers between calls.
//
// A page of a fresh allocation costs a fault on its first touch, several
// microseconds on a virtual machine. The 2560 x 2000 map's stages allocated
// ~135 MB of such arrays per call, and the faults cost more than the work:
// with glibc told to keep freed memory (MALLOC_TRIM_THRESHOLD_ / MMAP_THRESHOLD_,
// segmentation_bench 3) clustering took 56 instead of 209 ms and restoration
// 32 instead of 120 ms. A buffer that keeps its capacity is assigned (filled)
// each call: same values as a fresh one, warm pages. The functions stay
// stateless to their callers: every buffer is fully rewritten before use and
// is private to its function and thread. The price is the memory: it stays
// reserved for the largest map the thread has seen.
//
// Usage, inside a function:
//     thread_local std::vector<int32_t> owner_buffer;
//     std::vector<int32_t>& owner = scratch(owner_buffer, map.size(), -1);
#include <cstddef>
#include <vector>

namespace pickcell {

template <class T>
std::vector<T>& scratch(std::vector<T>& buffer, std::size_t n, const T& value) {
    buffer.assign(n, value);
    return buffer;
}

}  // namespace pickcell
