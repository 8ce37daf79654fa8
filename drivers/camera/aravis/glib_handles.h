// Owning handles for the glib objects the Aravis backend holds, so every path out of a function
// (including a thrown gridscan::Error) releases them.
#pragma once

#include <glib-object.h>

#include <memory>
#include <string>
#include <string_view>

#include "pipeline/core/error.h"

namespace gridscan::drivers {

struct GObjectUnref {
  void operator()(void* object) const {
    if (object) g_object_unref(object);
  }
};
template <typename T>
using GObjectPtr = std::unique_ptr<T, GObjectUnref>;

struct GFree {
  void operator()(void* memory) const { g_free(memory); }
};
template <typename T>
using GMemoryPtr = std::unique_ptr<T, GFree>;

// Collects one GError from an Aravis call; check() turns it into a gridscan::Error
// "<who>: <doing>: <glib's message>" and frees it.
class GErrorSink {
 public:
  GErrorSink() = default;
  GErrorSink(const GErrorSink&) = delete;
  GErrorSink& operator=(const GErrorSink&) = delete;
  ~GErrorSink() { g_clear_error(&error_); }

  GError** out() { return &error_; }
  bool failed() const { return error_ != nullptr; }

  void check(std::string_view who, std::string_view doing) {
    if (!error_) return;
    std::string message = std::string(who) + ": " + std::string(doing) + ": " + error_->message;
    g_clear_error(&error_);
    throw Error(message);
  }

 private:
  GError* error_ = nullptr;
};

}  // namespace gridscan::drivers
