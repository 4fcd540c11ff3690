// NumPy .npy arrays (format versions 1.0, 2.0, 3.0; numpy/lib/format.py documents the layout):
//   "\x93NUMPY" major minor | header length (uint16 LE for 1.0, uint32 LE for 2.0/3.0) |
//   header: a Python dict literal {'descr': '<f8', 'fortran_order': False, 'shape': (M, N), }
//   padded with spaces to a multiple of 64 bytes and ended by '\n' | the raw array data.
// Debian has no C++ .npy library (no cnpy or xtensor-io package in bookworm), so the header is
// read here: exactly those three keys, nothing else, any other text is refused. Values are read
// into doubles (numeric dtypes b1, i1/u1, i2/u2, i4/u4, i8/u8, f4, f8, either byte order);
// shapes of 1 or 2 dimensions (a 1-D array of n reads as n x 1). Object, string, complex and
// structured dtypes are refused with the dtype named.
#pragma once

#include <Eigen/Core>
#include <filesystem>

namespace hcsl::spc {

// Reads a 1-D or 2-D numeric .npy array as doubles (rows x cols as stored; C or Fortran order
// handled). Throws IoError naming the file and what is wrong.
Eigen::MatrixXd read_npy(const std::filesystem::path& path);

// Writes a 2-D array (version 1.0, C order) atomically, as little-endian float64 ('<f8') or,
// with as_float32, float32 ('<f4').
void write_npy(const std::filesystem::path& path, const Eigen::MatrixXd& values,
               bool as_float32 = false);

}  // namespace hcsl::spc
