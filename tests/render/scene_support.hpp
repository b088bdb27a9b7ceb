#pragma once
// Helpers shared by the scene tests.

#include <variant>
#include <vector>

#include "render/scene.hpp"

namespace skelarm::render::test {

/// The items of type T in `s`, in drawing order.
template <class T>
std::vector<const T*> items_of(const Scene& s) {
  std::vector<const T*> out;
  for (const Item& i : s.items)
    if (const T* p = std::get_if<T>(&i)) out.push_back(p);
  return out;
}

}  // namespace skelarm::render::test
