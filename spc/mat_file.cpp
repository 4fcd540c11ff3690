#include "spc/mat_file.hpp"

#include <matio.h>

#include <cstdint>
#include <cstring>
#include <memory>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

namespace hcsl::spc {

namespace {

void quiet_log(int /*level*/, char* /*message*/) {}

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatFile = std::unique_ptr<mat_t, MatCloser>;
using MatVar = std::unique_ptr<matvar_t, VarFreer>;

MatFile open(const std::filesystem::path& path) {
  static const int log_init = Mat_LogInitFunc("hcsl", quiet_log);
  (void)log_init;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(path.string(), "no such .mat file");
  MatFile m(Mat_Open(path.string().c_str(), MAT_ACC_RDONLY));
  if (!m)
    throw IoError(path.string(),
                  "not a MATLAB .mat file that libmatio can read (MAT v4, v5 and v7.3 are "
                  "supported; is it an older, newer or damaged file?)");
  register_input(path);
  return m;
}

std::string class_name(matio_classes c) {
  switch (c) {
    case MAT_C_CELL:
      return "a cell array";
    case MAT_C_STRUCT:
      return "a struct";
    case MAT_C_OBJECT:
      return "an object";
    case MAT_C_CHAR:
      return "a char array";
    case MAT_C_SPARSE:
      return "a sparse matrix";
    case MAT_C_FUNCTION:
      return "a function handle";
    case MAT_C_EMPTY:
      return "empty";
    default:
      return "an unsupported class";
  }
}

template <typename T>
void copy_as_double(const void* data, Eigen::MatrixXd& out) {
  const T* p = static_cast<const T*>(data);
  for (Eigen::Index i = 0; i < out.size(); ++i) out.data()[i] = static_cast<double>(p[i]);
}

}  // namespace

std::string mat_file_version(const std::filesystem::path& path) {
  MatFile m = open(path);
  switch (Mat_GetVersion(m.get())) {
    case MAT_FT_MAT4:
      return "v4";
    case MAT_FT_MAT5:
      return "v5";
    case MAT_FT_MAT73:
      return "v7.3";
    default:
      return "unknown";
  }
}

std::vector<std::string> mat_variable_names(const std::filesystem::path& path) {
  MatFile m = open(path);
  std::vector<std::string> names;
  while (matvar_t* v = Mat_VarReadNextInfo(m.get())) {
    MatVar owned(v);
    if (v->name) names.emplace_back(v->name);
    if (names.size() > 10000) break;
  }
  return names;
}

Eigen::MatrixXd read_mat_variable(const std::filesystem::path& path, const std::string& name) {
  const std::string file = path.string();
  MatFile m = open(path);
  MatVar info(Mat_VarReadInfo(m.get(), name.c_str()));
  if (!info) {
    std::string present;
    for (const auto& n : mat_variable_names(path)) present += (present.empty() ? "" : ", ") + n;
    throw IoError(file, "no variable '" + name + "' in the .mat file (it holds: " +
                            (present.empty() ? std::string("nothing") : present) + ")");
  }
  const std::string where = "variable '" + name + "': ";
  if (info->isComplex) throw IoError(file, where + "complex values are not supported");
  const matio_classes c = info->class_type;
  const bool numeric = c == MAT_C_DOUBLE || c == MAT_C_SINGLE || c == MAT_C_INT8 ||
                       c == MAT_C_UINT8 || c == MAT_C_INT16 || c == MAT_C_UINT16 ||
                       c == MAT_C_INT32 || c == MAT_C_UINT32 || c == MAT_C_INT64 ||
                       c == MAT_C_UINT64;
  if (!numeric) throw IoError(file, where + "is " + class_name(c) + ", not a numeric matrix");
  if (info->rank != 2)
    throw IoError(
        file, where + "has " + std::to_string(info->rank) + " dimensions (expected a 2-D matrix)");
  const auto rows = static_cast<Eigen::Index>(info->dims[0]);
  const auto cols = static_cast<Eigen::Index>(info->dims[1]);
  if (rows * cols > (Eigen::Index{1} << 31)) throw IoError(file, where + "is too large");
  info.reset();
  MatVar var(Mat_VarRead(m.get(), name.c_str()));
  if (!var || (rows * cols > 0 && !var->data))
    throw IoError(file, where + "its data could not be read (damaged file?)");
  Eigen::MatrixXd out(rows, cols);
  switch (c) {
    case MAT_C_DOUBLE:
      copy_as_double<double>(var->data, out);
      break;
    case MAT_C_SINGLE:
      copy_as_double<float>(var->data, out);
      break;
    case MAT_C_INT8:
      copy_as_double<std::int8_t>(var->data, out);
      break;
    case MAT_C_UINT8:
      copy_as_double<std::uint8_t>(var->data, out);
      break;
    case MAT_C_INT16:
      copy_as_double<std::int16_t>(var->data, out);
      break;
    case MAT_C_UINT16:
      copy_as_double<std::uint16_t>(var->data, out);
      break;
    case MAT_C_INT32:
      copy_as_double<std::int32_t>(var->data, out);
      break;
    case MAT_C_UINT32:
      copy_as_double<std::uint32_t>(var->data, out);
      break;
    case MAT_C_INT64:
      copy_as_double<std::int64_t>(var->data, out);
      break;
    default:
      copy_as_double<std::uint64_t>(var->data, out);
      break;
  }
  return out;
}

}  // namespace hcsl::spc
