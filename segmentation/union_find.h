#pragma once
// Disjoint sets over 0..n-1 with path halving; the smaller index becomes the
// root, so roots (and the cluster order derived from them) are deterministic.
#include <cstdint>
#include <vector>

namespace pickcell {

class UnionFind {
  public:
    explicit UnionFind(std::size_t n) : parent_(own_) { reset(n); }
    // Over caller-owned storage (a scratch buffer kept between calls).
    UnionFind(std::vector<int32_t>& storage, std::size_t n) : parent_(storage) { reset(n); }
    UnionFind(const UnionFind&) = delete;
    UnionFind& operator=(const UnionFind&) = delete;
    int32_t find(int32_t i) {
        while (parent_[i] != i) {
            parent_[i] = parent_[parent_[i]];
            i = parent_[i];
        }
        return i;
    }
    void unite(int32_t a, int32_t b) {
        a = find(a);
        b = find(b);
        if (a == b) return;
        if (a < b) {
            parent_[b] = a;
        } else {
            parent_[a] = b;
        }
    }

  private:
    void reset(std::size_t n) {
        parent_.resize(n);
        for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<int32_t>(i);
    }
    std::vector<int32_t> own_;
    std::vector<int32_t>& parent_;
};

}  // namespace pickcell
