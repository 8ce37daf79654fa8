// GridMesh: triangles over a patch's pixels. A vertex is a pixel index (v * width + u) of the patch
// it was made from, so the mesh stores no coordinates: points come from the patch's depth and rays.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace gridscan {

// std::allocator, except that resize() leaves new elements uninitialised (default- rather than
// value-initialised): triangulate sizes the list to its bound and writes only what it makes,
// without zero-filling megabytes first.
template <typename T>
struct UninitialisedAllocator : std::allocator<T> {
  UninitialisedAllocator() = default;
  template <typename U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

struct GridMesh {
  using Triangle = std::array<std::uint32_t, 3>;
  using Triangles = std::vector<Triangle, UninitialisedAllocator<Triangle>>;

  int width = 0;  // of the patch the indices refer to
  int height = 0;
  Triangles triangles;  // counter-clockwise seen from the camera
};

}  // namespace gridscan
