#include "nn/dataset.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/hash.hpp"
#include "core/image.hpp"
#include "core/random.hpp"

namespace fs = std::filesystem;

namespace hcsl::nn {

namespace {

// Whole file through zlib (gzread reads plain files unchanged).
std::string read_maybe_gzip(const fs::path& path) {
  if (!fs::exists(path)) throw IoError(path.string(), "file not found");
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw IoError(path.string(), "cannot open for reading");
  std::string out;
  char buffer[1 << 16];
  for (;;) {
    int got = gzread(f, buffer, sizeof buffer);
    if (got < 0) {
      int code = 0;
      std::string msg = gzerror(f, &code);
      gzclose(f);
      throw IoError(path.string(), "read failed (" + msg + ")");
    }
    if (got == 0) break;
    out.append(buffer, static_cast<std::size_t>(got));
  }
  gzclose(f);
  return out;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void set_shape_from_pixels(Dataset& d, std::int64_t pixels) {
  auto side = static_cast<std::int64_t>(std::llround(std::sqrt(static_cast<double>(pixels))));
  if (side * side == pixels) {
    d.width = d.height = static_cast<int>(side);
  } else {
    d.width = static_cast<int>(pixels);
    d.height = 1;
  }
}

}  // namespace

void check_finite(const Dataset& d) {
  for (Eigen::Index j = 0; j < d.images.cols(); ++j)
    for (Eigen::Index i = 0; i < d.images.rows(); ++i)
      if (!std::isfinite(d.images(i, j))) {
        const std::string sample = static_cast<std::size_t>(j) < d.sample_names.size()
                                       ? d.sample_names[static_cast<std::size_t>(j)]
                                       : "sample " + std::to_string(j);
        const int w = std::max(d.width, 1);
        throw ValueError(d.source + ": " + sample + ": pixel (" + std::to_string(i % w) + ", " +
                         std::to_string(i / w) + ") is not a finite number");
      }
}

Dataset read_image_folder(const fs::path& dir) {
  if (!fs::exists(dir)) throw IoError(dir.string(), "dataset folder not found");
  if (!fs::is_directory(dir)) throw IoError(dir.string(), "not a directory");
  Dataset d;
  d.source = dir.string();
  std::vector<std::string> folders;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string()[0] != '.')
      folders.push_back(e.path().filename().string());
  std::sort(folders.begin(), folders.end());
  fs::path manifest = dir / "dataset.json";
  if (fs::exists(manifest)) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_text_file(manifest));
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(manifest.string(), 0, "", std::string("invalid JSON: ") + e.what());
    }
    if (!j.is_object() || j.value("format", std::string()) != "hcsl-dataset")
      throw ConfigError(manifest.string(), 0, "format", "expected \"hcsl-dataset\"");
    if (!j.contains("version") || j["version"] != 1)
      throw ConfigError(manifest.string(), 0, "version", "expected version 1");
    if (!j.contains("classes") || !j["classes"].is_array() || j["classes"].empty())
      throw ConfigError(manifest.string(), 0, "classes", "expected a non-empty array of names");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < j["classes"].size(); ++i) {
      const auto& c = j["classes"][i];
      std::string key = "classes[" + std::to_string(i) + "]";
      if (!c.is_string()) throw ConfigError(manifest.string(), 0, key, "expected a string");
      std::string name = c.get<std::string>();
      if (!seen.insert(name).second)
        throw ConfigError(manifest.string(), 0, key, "class '" + name + "' is listed twice");
      if (!fs::is_directory(dir / name))
        throw ConfigError(
            manifest.string(), 0, key,
            "unknown class '" + name + "': there is no folder " + (dir / name).string());
      d.class_names.push_back(name);
    }
  } else {
    d.class_names = folders;
  }
  if (d.class_names.empty())
    throw ValueError(dir.string() + ": no class folders (expected DIR/<class>/*.png)");
  std::vector<Image> images;
  for (int c = 0; c < d.classes(); ++c) {
    fs::path folder = dir / d.class_names[c];
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(folder)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (e.is_regular_file() && ext == ".png") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty())
      throw ValueError(folder.string() + ": class folder '" + d.class_names[c] +
                       "' has no .png images");
    for (const auto& f : files) {
      Image img = read_png(f);
      if (images.empty()) {
        d.width = img.width;
        d.height = img.height;
      } else if (img.width != d.width || img.height != d.height) {
        throw ValueError(f.string() + ": image is " + std::to_string(img.width) + " x " +
                         std::to_string(img.height) + ", expected " + std::to_string(d.width) +
                         " x " + std::to_string(d.height) + " like " + d.sample_names.front() +
                         " (all images of a dataset must have one size)");
      }
      images.push_back(std::move(img));
      d.labels.push_back(c);
      d.sample_names.push_back((fs::path(d.class_names[c]) / f.filename()).string());
    }
  }
  d.images.resize(static_cast<Eigen::Index>(d.width) * d.height,
                  static_cast<Eigen::Index>(images.size()));
  for (std::size_t j = 0; j < images.size(); ++j)
    std::memcpy(d.images.col(static_cast<Eigen::Index>(j)).data(), images[j].data.data(),
                images[j].data.size() * sizeof(float));
  check_finite(d);
  return d;
}

namespace {

std::uint32_t big_endian32(const std::string& bytes, std::size_t offset) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data()) + offset;
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

}  // namespace

Dataset read_idx(const fs::path& images_path, const fs::path& labels_path) {
  if (labels_path.empty())
    throw ValueError(images_path.string() +
                     ": an IDX images file needs its labels file (--labels FILE)");
  std::string img = read_maybe_gzip(images_path);
  std::string lab = read_maybe_gzip(labels_path);
  if (img.size() < 16 || big_endian32(img, 0) != 0x00000803)
    throw IoError(images_path.string(),
                  "not an IDX ubyte images file (expected magic 0x00000803, 3 dimensions)");
  if (lab.size() < 8 || big_endian32(lab, 0) != 0x00000801)
    throw IoError(labels_path.string(),
                  "not an IDX ubyte labels file (expected magic 0x00000801, 1 dimension)");
  std::uint32_t count = big_endian32(img, 4), rows = big_endian32(img, 8),
                cols = big_endian32(img, 12);
  std::uint32_t label_count = big_endian32(lab, 4);
  const std::uint64_t pixels = std::uint64_t{rows} * cols;  // < 2^64 for 32-bit dims
  const std::string dims = std::to_string(count) + " images of " + std::to_string(rows) + " x " +
                           std::to_string(cols) + " pixels";
  if (rows == 0 || cols == 0)
    throw IoError(images_path.string(), "the IDX header gives " + dims + "; images need pixels");
  // 16 + pixels * count must neither wrap around nor exceed the file: a hostile header could
  // otherwise pass the size check modulo 2^64 and ask for petabytes.
  std::uint64_t pixel_bytes = 0;
  const bool overflow = __builtin_mul_overflow(pixels, std::uint64_t{count}, &pixel_bytes);
  if (overflow || pixel_bytes > img.size())
    throw IoError(images_path.string(),
                  "the IDX header gives " + dims + ", " +
                      (overflow ? std::string("more than 2^64 bytes")
                                : std::to_string(16 + pixel_bytes) + " bytes") +
                      ", but the file has " + std::to_string(img.size()) + " bytes");
  if (img.size() != 16 + pixel_bytes)
    throw IoError(images_path.string(), "expected " + std::to_string(16 + pixels * count) +
                                            " bytes for " + std::to_string(count) + " images of " +
                                            std::to_string(rows) + " x " + std::to_string(cols) +
                                            ", the file has " + std::to_string(img.size()));
  if (label_count != count || lab.size() != 8 + std::uint64_t{count})
    throw IoError(labels_path.string(), "expected " + std::to_string(count) +
                                            " labels (one per image of " + images_path.string() +
                                            "), the file holds " + std::to_string(label_count));
  Dataset d;
  d.source = images_path.string();
  d.width = static_cast<int>(cols);
  d.height = static_cast<int>(rows);
  d.images.resize(static_cast<Eigen::Index>(pixels), static_cast<Eigen::Index>(count));
  const auto* p = reinterpret_cast<const unsigned char*>(img.data()) + 16;
  for (std::uint32_t j = 0; j < count; ++j)
    for (std::uint64_t i = 0; i < pixels; ++i)
      d.images(static_cast<Eigen::Index>(i), j) = static_cast<float>(p[j * pixels + i]);
  const auto* q = reinterpret_cast<const unsigned char*>(lab.data()) + 8;
  int max_label = 0;
  for (std::uint32_t j = 0; j < count; ++j) max_label = std::max(max_label, int{q[j]});
  std::vector<int> used(static_cast<std::size_t>(max_label) + 1, -1);
  for (std::uint32_t j = 0; j < count; ++j) used[q[j]] = 1;
  for (int v = 0; v <= max_label; ++v)
    if (used[v] > 0) {
      used[v] = static_cast<int>(d.class_names.size());
      d.class_names.push_back(std::to_string(v));
    }
  for (std::uint32_t j = 0; j < count; ++j) {
    d.labels.push_back(used[q[j]]);
    d.sample_names.push_back("image " + std::to_string(j));
  }
  check_finite(d);
  return d;
}

namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    std::size_t comma = line.find(',', start);
    std::string f =
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    while (!f.empty() && (f.back() == ' ' || f.back() == '\r' || f.back() == '\t')) f.pop_back();
    std::size_t first = f.find_first_not_of(" \t");
    fields.push_back(first == std::string::npos ? std::string() : f.substr(first));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace

Dataset read_csv(const fs::path& path) {
  std::string text = read_maybe_gzip(path);
  Dataset d;
  d.source = path.string();
  std::vector<std::vector<float>> rows;
  std::vector<std::string> label_text;
  std::size_t width = 0;
  std::size_t pos = 0;
  int line_no = 0;
  bool first_data = true;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    std::string line = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto fields = split_csv_line(line);
    std::vector<float> pixels;
    bool numeric = true;
    for (std::size_t i = 0; i + 1 < fields.size(); ++i) {
      double v = 0.0;
      if (!parse_number(fields[i], v)) {
        numeric = false;
        break;
      }
      const auto f = static_cast<float>(v);
      if (!std::isfinite(f))  // "nan", "inf", or beyond float's range (1e39)
        throw ValueError(path.string() + ":" + std::to_string(line_no) + ": column " +
                         std::to_string(i + 1) + ": pixel value '" + fields[i] +
                         "' is not a finite number (as a 32-bit float)");
      pixels.push_back(f);
    }
    if (!numeric) {
      if (first_data && rows.empty()) {  // a header row
        first_data = false;
        continue;
      }
      throw IoError(path.string() + ":" + std::to_string(line_no),
                    "expected numeric pixel values followed by a label");
    }
    first_data = false;
    if (fields.size() < 2)
      throw IoError(path.string() + ":" + std::to_string(line_no),
                    "expected at least one pixel value and a label");
    if (width == 0) width = pixels.size();
    if (pixels.size() != width)
      throw ValueError(path.string() + ":" + std::to_string(line_no) + ": row has " +
                       std::to_string(pixels.size()) + " pixel values, expected " +
                       std::to_string(width) + " like the first row (mixed image sizes)");
    rows.push_back(std::move(pixels));
    label_text.push_back(fields.back());
  }
  if (rows.empty()) throw IoError(path.string(), "no data rows");
  // Class names: numeric labels sorted numerically (printed as integers when integral),
  // otherwise the distinct strings sorted.
  bool all_numeric = true;
  std::vector<double> values(label_text.size());
  // A label such as "nan" or "inf" is a name: numeric labels must sort, so they must be finite.
  for (std::size_t i = 0; i < label_text.size(); ++i)
    all_numeric &= parse_number(label_text[i], values[i]) && std::isfinite(values[i]);
  std::map<std::string, int> index;
  if (all_numeric) {
    std::vector<double> distinct = values;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    for (double v : distinct) {
      // Integral labels print as integers; beyond 2^53 a cast to long long could overflow (UB).
      std::string name = v == std::floor(v) && std::fabs(v) < 9.0e15
                             ? std::to_string(static_cast<long long>(v))
                             : std::to_string(v);
      d.class_names.push_back(name);
    }
    for (double v : values)
      d.labels.push_back(static_cast<int>(std::lower_bound(distinct.begin(), distinct.end(), v) -
                                          distinct.begin()));
  } else {
    std::set<std::string> distinct(label_text.begin(), label_text.end());
    for (const auto& s : distinct) {
      index[s] = static_cast<int>(d.class_names.size());
      d.class_names.push_back(s);
    }
    for (const auto& s : label_text) d.labels.push_back(index[s]);
  }
  d.images.resize(static_cast<Eigen::Index>(width), static_cast<Eigen::Index>(rows.size()));
  for (std::size_t j = 0; j < rows.size(); ++j) {
    for (std::size_t i = 0; i < width; ++i)
      d.images(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[j][i];
    d.sample_names.push_back("row " + std::to_string(j));
  }
  set_shape_from_pixels(d, static_cast<std::int64_t>(width));
  check_finite(d);
  return d;
}

Dataset read_dataset(const fs::path& path, const fs::path& labels) {
  if (fs::is_directory(path)) return read_image_folder(path);
  if (!fs::exists(path)) throw IoError(path.string(), "dataset not found");
  std::string name = path.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), ::tolower);
  if (ends_with(name, ".csv") || ends_with(name, ".csv.gz")) return read_csv(path);
  return read_idx(path, labels);
}

Split split_dataset(const std::vector<int>& labels, int classes, const SplitOptions& options) {
  if (!(options.train > 0.0 && options.validation >= 0.0 &&
        options.train + options.validation <= 1.0))
    throw ValueError("split fractions: need train > 0, validation >= 0, train + validation <= 1");
  Split s;
  auto divide = [&](std::vector<std::int64_t> idx, std::uint64_t stream) {
    Rng rng(options.seed, 4, stream);
    rng.shuffle(idx);
    auto n = static_cast<double>(idx.size());
    auto n_train = static_cast<std::size_t>(std::llround(options.train * n));
    auto n_val = static_cast<std::size_t>(std::llround(options.validation * n));
    n_val = std::min(n_val, idx.size() - n_train);
    s.train.insert(s.train.end(), idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(n_train));
    s.validation.insert(s.validation.end(), idx.begin() + static_cast<std::ptrdiff_t>(n_train),
                        idx.begin() + static_cast<std::ptrdiff_t>(n_train + n_val));
    s.test.insert(s.test.end(), idx.begin() + static_cast<std::ptrdiff_t>(n_train + n_val),
                  idx.end());
  };
  if (options.stratified) {
    for (int c = 0; c < classes; ++c) {
      std::vector<std::int64_t> idx;
      for (std::size_t i = 0; i < labels.size(); ++i)
        if (labels[i] == c) idx.push_back(static_cast<std::int64_t>(i));
      divide(idx, static_cast<std::uint64_t>(c) + 1);
    }
  } else {
    std::vector<std::int64_t> idx(labels.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::int64_t>(i);
    divide(idx, 0);
  }
  return s;
}

Eigen::MatrixXd columns(const Eigen::MatrixXd& m, const std::vector<std::int64_t>& indices) {
  Eigen::MatrixXd out(m.rows(), static_cast<Eigen::Index>(indices.size()));
  for (std::size_t j = 0; j < indices.size(); ++j)
    out.col(static_cast<Eigen::Index>(j)) = m.col(indices[j]);
  return out;
}

Eigen::MatrixXf columns(const Eigen::MatrixXf& m, const std::vector<std::int64_t>& indices) {
  Eigen::MatrixXf out(m.rows(), static_cast<Eigen::Index>(indices.size()));
  for (std::size_t j = 0; j < indices.size(); ++j)
    out.col(static_cast<Eigen::Index>(j)) = m.col(indices[j]);
  return out;
}

std::vector<int> pick(const std::vector<int>& labels, const std::vector<std::int64_t>& indices) {
  std::vector<int> out;
  out.reserve(indices.size());
  for (auto i : indices) out.push_back(labels[static_cast<std::size_t>(i)]);
  return out;
}

}  // namespace hcsl::nn
