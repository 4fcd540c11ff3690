// hcsl's typed errors as Python exceptions. Every C++ hcsl::Error that leaves a binding becomes
// one of these, carrying what() unchanged: the same one line the command line prints after
// "hcsl: error: " (a ConfigError reads "FILE:LINE: KEY.PATH: MESSAGE").
//   hcsl.Error(RuntimeError)                 base of all of them
//   hcsl.ConfigError(hcsl.Error)             .file, .line (0 = unknown), .key_path, .message
//   hcsl.IoError(hcsl.Error, OSError)        .path
//   hcsl.ValueError(hcsl.Error, ValueError)  a value out of range
// so `except ValueError` and `except OSError` catch what Python users expect them to.
#pragma once

#include <pybind11/pybind11.h>

namespace hcsl::python {

// Creates the exception classes in `m` and registers the C++ -> Python translator.
void register_errors(pybind11::module_& m);

}  // namespace hcsl::python
