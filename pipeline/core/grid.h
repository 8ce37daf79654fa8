// Grid<T>: an owning, contiguous 2D array; GridView<T>: a borrowed window into one, with a stride.
// Pixel (u, v) is (column, row); element (u, v) lives at data[v * stride + u].
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <variant>

namespace gridscan {

// A non-owning view. The viewed memory must outlive the view.
template <typename T>
class GridView {
 public:
  GridView() = default;
  GridView(T* data, int width, int height, std::ptrdiff_t stride)
      : data_(data), width_(width), height_(height), stride_(stride) {}
  GridView(T* data, int width, int height) : GridView(data, width, height, width) {}

  // A view of T converts to a view of const T.
  operator GridView<const T>() const { return {data_, width_, height_, stride_}; }

  int width() const { return width_; }
  int height() const { return height_; }
  std::ptrdiff_t stride() const { return stride_; }
  std::size_t size() const { return std::size_t(width_) * std::size_t(height_); }
  bool empty() const { return width_ == 0 || height_ == 0; }
  bool contiguous() const { return stride_ == width_; }
  T* data() const { return data_; }

  T& operator()(int u, int v) const {
    assert(u >= 0 && u < width_ && v >= 0 && v < height_);
    return data_[std::ptrdiff_t(v) * stride_ + u];
  }
  T* row(int v) const { return data_ + std::ptrdiff_t(v) * stride_; }
  bool contains(int u, int v) const { return u >= 0 && u < width_ && v >= 0 && v < height_; }

  // The window [u0, u0 + w) x [v0, v0 + h), sharing this view's memory.
  GridView window(int u0, int v0, int w, int h) const {
    assert(u0 >= 0 && v0 >= 0 && u0 + w <= width_ && v0 + h <= height_);
    return {data_ + std::ptrdiff_t(v0) * stride_ + u0, w, h, stride_};
  }

 private:
  T* data_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::ptrdiff_t stride_ = 0;
};

// An owning grid with contiguous rows (stride == width), 64-byte aligned so rows vectorise.
template <typename T>
class Grid {
  static_assert(std::is_trivially_copyable_v<T>, "Grid holds plain pixel values");

 public:
  static constexpr std::size_t kAlignment = 64;

  Grid() = default;
  Grid(int width, int height) { allocate(width, height); }
  Grid(int width, int height, T fill) : Grid(width, height) { this->fill(fill); }

  Grid(const Grid& other) : Grid(other.width_, other.height_) {
    if (size()) std::memcpy(data_.get(), other.data_.get(), size() * sizeof(T));
  }
  Grid& operator=(const Grid& other) {
    if (this != &other) *this = Grid(other);
    return *this;
  }
  Grid(Grid&& other) noexcept
      : data_(std::move(other.data_)), width_(other.width_), height_(other.height_) {
    other.width_ = other.height_ = 0;
  }
  Grid& operator=(Grid&& other) noexcept {
    data_ = std::move(other.data_);
    width_ = other.width_;
    height_ = other.height_;
    other.width_ = other.height_ = 0;
    return *this;
  }

  int width() const { return width_; }
  int height() const { return height_; }
  std::ptrdiff_t stride() const { return width_; }
  std::size_t size() const { return std::size_t(width_) * std::size_t(height_); }
  std::size_t bytes() const { return size() * sizeof(T); }
  bool empty() const { return size() == 0; }

  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  T* row(int v) { return data() + std::ptrdiff_t(v) * width_; }
  const T* row(int v) const { return data() + std::ptrdiff_t(v) * width_; }
  T& operator()(int u, int v) {
    assert(u >= 0 && u < width_ && v >= 0 && v < height_);
    return data_[std::ptrdiff_t(v) * width_ + u];
  }
  const T& operator()(int u, int v) const {
    assert(u >= 0 && u < width_ && v >= 0 && v < height_);
    return data_[std::ptrdiff_t(v) * width_ + u];
  }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  bool contains(int u, int v) const { return u >= 0 && u < width_ && v >= 0 && v < height_; }

  void fill(T value) {
    T* p = data();
    for (std::size_t i = 0, n = size(); i < n; ++i) p[i] = value;
  }

  GridView<T> view() { return {data(), width_, height_, width_}; }
  GridView<const T> view() const { return {data(), width_, height_, width_}; }
  operator GridView<T>() { return view(); }
  operator GridView<const T>() const { return view(); }

 private:
  struct AlignedDelete {
    void operator()(T* p) const { ::operator delete[](p, std::align_val_t(kAlignment)); }
  };

  void allocate(int width, int height) {
    assert(width >= 0 && height >= 0);
    width_ = width;
    height_ = height;
    if (size() == 0) return;
    data_.reset(static_cast<T*>(::operator new[](bytes(), std::align_val_t(kAlignment))));
  }

  std::unique_ptr<T[], AlignedDelete> data_;
  int width_ = 0;
  int height_ = 0;
};

using Image8 = Grid<std::uint8_t>;
using Image16 = Grid<std::uint16_t>;
// A camera frame's samples: Image8 for an 8-bit sensor, Image16 (low bits significant) otherwise.
using FrameImage = std::variant<Image8, Image16>;
using ImageView8 = GridView<const std::uint8_t>;
using ImageView16 = GridView<const std::uint16_t>;

}  // namespace gridscan
