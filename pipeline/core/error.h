// The one exception type for bad input: a config, calibration or patch file, a wire message, a
// device answer. The message names the thing and says what is wrong with it.
#pragma once

#include <stdexcept>
#include <string>

namespace gridscan {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gridscan
