// Union-find over runs of pixels (the connected-component labelling of sampled_component.cpp
// and colour_labeller.cpp), with path halving; the earlier run (smaller index) is the root, so
// a component's root is its first run in raster order.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace brickfit {

inline int root_of(std::vector<std::int32_t>& parent, int k) {
  while (parent[k] != k) {
    parent[k] = parent[parent[k]];
    k = parent[k];
  }
  return k;
}

inline void join(std::vector<std::int32_t>& parent, int a, int b) {
  a = root_of(parent, a);
  b = root_of(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

}  // namespace brickfit
