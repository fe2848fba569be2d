// The one error type of the description stage. Its message is a single line that names the
// file, the line or key, what was expected and what was found, e.g.
//   models/arm.yaml:14: arm.joints[2].link.inertial.mass: expected a mass >= 0, found -0.2
// The command line prints it as is on stderr and exits non-zero.
#pragma once

#include "io/error.hpp"

namespace ars::gen {

class DescriptionError : public io::InputError {
 public:
  using io::InputError::InputError;
};

}  // namespace ars::gen
