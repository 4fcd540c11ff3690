#include "spc/npy_file.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

namespace hcsl::spc {

namespace {

struct NpyHeader {
  char byte_order = '<';  // '<', '>' or '|'
  char kind = 'f';        // 'b', 'i', 'u', 'f'
  int item_bytes = 8;
  bool fortran_order = false;
  std::vector<std::int64_t> shape;
};

// A strict reader of the header's dict literal.
class HeaderParser {
 public:
  HeaderParser(std::string text, std::string file)
      : m_text(std::move(text)), m_file(std::move(file)) {}

  NpyHeader parse() {
    NpyHeader h;
    bool have_descr = false, have_order = false, have_shape = false;
    expect('{');
    for (;;) {
      skip_space();
      if (peek() == '}') break;
      const std::string key = quoted();
      expect(':');
      if (key == "descr") {
        parse_descr(quoted(), h);
        have_descr = true;
      } else if (key == "fortran_order") {
        skip_space();
        if (m_text.compare(m_pos, 4, "True") == 0) {
          h.fortran_order = true;
          m_pos += 4;
        } else if (m_text.compare(m_pos, 5, "False") == 0) {
          m_pos += 5;
        } else {
          fail("fortran_order is neither True nor False");
        }
        have_order = true;
      } else if (key == "shape") {
        expect('(');
        for (;;) {
          skip_space();
          if (peek() == ')') break;
          h.shape.push_back(integer());
          skip_space();
          if (peek() == ',') ++m_pos;
        }
        expect(')');
        have_shape = true;
      } else {
        fail("unexpected header key '" + key + "'");
      }
      skip_space();
      if (peek() == ',') ++m_pos;
    }
    expect('}');
    if (!have_descr || !have_order || !have_shape)
      fail("the header lacks one of 'descr', 'fortran_order', 'shape'");
    return h;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(m_file, "not a readable .npy header: " + what);
  }
  void skip_space() {
    while (m_pos < m_text.size() && (m_text[m_pos] == ' ' || m_text[m_pos] == '\n')) ++m_pos;
  }
  char peek() const { return m_pos < m_text.size() ? m_text[m_pos] : '\0'; }
  void expect(char c) {
    skip_space();
    if (peek() != c) fail(fmt::format("expected '{}' at offset {}", c, m_pos));
    ++m_pos;
  }
  std::string quoted() {
    skip_space();
    const char q = peek();
    if (q != '\'' && q != '"') fail(fmt::format("expected a quoted string at offset {}", m_pos));
    const std::size_t end = m_text.find(q, m_pos + 1);
    if (end == std::string::npos) fail("unterminated string");
    std::string s = m_text.substr(m_pos + 1, end - m_pos - 1);
    m_pos = end + 1;
    return s;
  }
  std::int64_t integer() {
    std::size_t start = m_pos;
    while (m_pos < m_text.size() && m_text[m_pos] >= '0' && m_text[m_pos] <= '9') ++m_pos;
    if (m_pos == start || m_pos - start > 15) fail("a shape entry is not a non-negative integer");
    return std::stoll(m_text.substr(start, m_pos - start));
  }
  void parse_descr(const std::string& d, NpyHeader& h) const {
    if (d.size() < 3 || (d[0] != '<' && d[0] != '>' && d[0] != '|' && d[0] != '='))
      fail("unsupported dtype '" + d + "' (expected a numeric dtype such as '<f8')");
    h.byte_order = d[0] == '=' ? '<' : d[0];
    h.kind = d[1];
    const std::string size = d.substr(2);
    if (size.empty() || size.size() > 1 || size[0] < '1' || size[0] > '8')
      fail("unsupported dtype '" + d + "'");
    h.item_bytes = size[0] - '0';
    const bool ok =
        (h.kind == 'f' && (h.item_bytes == 4 || h.item_bytes == 8)) ||
        ((h.kind == 'i' || h.kind == 'u') &&
         (h.item_bytes == 1 || h.item_bytes == 2 || h.item_bytes == 4 || h.item_bytes == 8)) ||
        (h.kind == 'b' && h.item_bytes == 1);
    if (!ok)
      fail("unsupported dtype '" + d +
           "' (numeric only: b1, i1-i8, u1-u8, f4, f8; no complex, string or object arrays)");
  }

  std::string m_text, m_file;
  std::size_t m_pos = 0;
};

double decode(const unsigned char* p, const NpyHeader& h) {
  unsigned char b[8];
  std::memcpy(b, p, static_cast<std::size_t>(h.item_bytes));
  const bool swap = (h.byte_order == '>') != (std::endian::native == std::endian::big);
  if (swap && h.item_bytes > 1)
    for (int i = 0; i < h.item_bytes / 2; ++i) std::swap(b[i], b[h.item_bytes - 1 - i]);
  auto as = [&](auto v) {
    std::memcpy(&v, b, sizeof(v));
    return static_cast<double>(v);
  };
  switch (h.kind) {
    case 'f':
      return h.item_bytes == 4 ? as(float{}) : as(double{});
    case 'b':
      return b[0] != 0 ? 1.0 : 0.0;
    case 'i':
      switch (h.item_bytes) {
        case 1:
          return as(std::int8_t{});
        case 2:
          return as(std::int16_t{});
        case 4:
          return as(std::int32_t{});
        default:
          return as(std::int64_t{});
      }
    default:
      switch (h.item_bytes) {
        case 1:
          return as(std::uint8_t{});
        case 2:
          return as(std::uint16_t{});
        case 4:
          return as(std::uint32_t{});
        default:
          return as(std::uint64_t{});
      }
  }
}

}  // namespace

Eigen::MatrixXd read_npy(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(file, "cannot open the .npy file");
  register_input(path);
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw IoError(file, "not a .npy file (no \\x93NUMPY magic)");
  const int major = static_cast<unsigned char>(magic[6]);
  std::uint32_t header_len = 0;
  if (major == 1) {
    unsigned char l[2];
    if (!in.read(reinterpret_cast<char*>(l), 2)) throw IoError(file, "truncated .npy header");
    header_len = l[0] | (l[1] << 8);
  } else if (major == 2 || major == 3) {
    unsigned char l[4];
    if (!in.read(reinterpret_cast<char*>(l), 4)) throw IoError(file, "truncated .npy header");
    header_len = l[0] | (l[1] << 8) | (l[2] << 16) | (static_cast<std::uint32_t>(l[3]) << 24);
  } else {
    throw IoError(file, fmt::format(".npy format version {} is not supported (1, 2 or 3)", major));
  }
  if (header_len > (1u << 20)) throw IoError(file, ".npy header longer than 1 MiB");
  std::string header(header_len, '\0');
  if (!in.read(header.data(), header_len)) throw IoError(file, "truncated .npy header");
  NpyHeader h = HeaderParser(header, file).parse();
  if (h.shape.size() > 2 || h.shape.empty())
    throw IoError(file,
                  fmt::format("a .npy array of {} dimensions (expected 1 or 2)", h.shape.size()));
  const std::int64_t rows = h.shape[0];
  const std::int64_t cols = h.shape.size() == 2 ? h.shape[1] : 1;
  if (rows > (std::int64_t{1} << 31) || cols > (std::int64_t{1} << 31) ||
      rows * cols > (std::int64_t{1} << 31))
    throw IoError(file, "the .npy array is too large");
  const auto bytes = static_cast<std::size_t>(rows * cols * h.item_bytes);
  std::vector<unsigned char> data(bytes);
  if (bytes > 0 &&
      !in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(bytes)))
    throw IoError(
        file, fmt::format("the .npy data is shorter than its shape ({} x {}) needs", rows, cols));
  Eigen::MatrixXd out(rows, cols);
  for (std::int64_t r = 0; r < rows; ++r)
    for (std::int64_t c = 0; c < cols; ++c) {
      const std::int64_t index = h.fortran_order ? r + rows * c : r * cols + c;
      out(r, c) = decode(data.data() + index * h.item_bytes, h);
    }
  return out;
}

void write_npy(const std::filesystem::path& path, const Eigen::MatrixXd& values, bool as_float32) {
  std::string header = fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': ({}, {}), }}",
                                   as_float32 ? "<f4" : "<f8", values.rows(), values.cols());
  // magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes.push_back(static_cast<char>(header.size() & 0xff));
  bytes.push_back(static_cast<char>(header.size() >> 8));
  bytes += header;
  static_assert(std::endian::native == std::endian::little,
                "write_npy assumes a little-endian host");
  for (Eigen::Index r = 0; r < values.rows(); ++r)
    for (Eigen::Index c = 0; c < values.cols(); ++c) {
      if (as_float32) {
        const auto f = static_cast<float>(values(r, c));
        bytes.append(reinterpret_cast<const char*>(&f), sizeof(f));
      } else {
        const double d = values(r, c);
        bytes.append(reinterpret_cast<const char*>(&d), sizeof(d));
      }
    }
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw IoError(tmp.string(), "write failed");
  });
}

}  // namespace hcsl::spc
