// MATLAB .mat variables through libmatio (Debian libmatio-dev): MAT v4, v5 (compressed or not)
// and v7.3 (HDF5; this Debian build of matio has HDF5 support). A variable is read as a real
// numeric 2-D matrix of doubles (MATLAB stores column-major; element (r, c) is (r, c) here).
// Refused, each with one IoError naming the file and the variable: a file matio cannot open
// (not a .mat, or a version it does not support), an absent variable (the message lists the
// variables present), a complex, sparse, cell, struct, char or N-D (N > 2) variable.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace hcsl::spc {

// "v4", "v5", "v7.3". Throws IoError when matio cannot open the file.
std::string mat_file_version(const std::filesystem::path& path);

// Names of the variables in the file, in file order.
std::vector<std::string> mat_variable_names(const std::filesystem::path& path);

Eigen::MatrixXd read_mat_variable(const std::filesystem::path& path, const std::string& name);

}  // namespace hcsl::spc
