#include "scene/vdb_io.hpp"

#include <openvdb/openvdb.h>

#include <openvdb/io/Stream.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <istream>
#include <iterator>
#include <mutex>
#include <streambuf>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/hash.hpp"
#include "core/log.hpp"

namespace hcsl::scene {
namespace {

void ensure_initialized() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

// Text from a file or from OpenVDB, made one short printable line: OpenVDB quotes what it
// read, which in a corrupt file may be megabytes of binary.
std::string bounded_text(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (out.size() >= kMaxVdbErrorChars) return out + "...";
    const auto u = static_cast<unsigned char>(c);
    out += u >= 0x20 && u < 0x7f ? c : '?';
  }
  return out;
}

// A read-only stream buffer over bytes in memory. Reading past the end makes the istream fail,
// and with exceptions enabled the failure throws at the read that ran out, before any length
// it would have read is used.
class MemoryBuffer : public std::streambuf {
 public:
  MemoryBuffer(const char* data, std::size_t size) {
    char* begin = const_cast<char*>(data);  // never written: the get area only
    setg(begin, begin, begin + size);
  }

 protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
    const off_type size = egptr() - eback();
    const off_type base = dir == std::ios_base::beg   ? 0
                          : dir == std::ios_base::cur ? gptr() - eback()
                                                      : size;
    const off_type target = base + off;
    if (target < 0 || target > size) return pos_type(off_type(-1));
    setg(eback(), eback() + target, egptr());
    return pos_type(target);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode mode) override {
    return seekoff(off_type(pos), std::ios_base::beg, mode);
  }
};

// hcsl's own files carry, in the file metadata, the FNV-1a 64 checksum (16 hex digits) of every
// byte from the grid count to the end. OpenVDB trusts the tree data it reads (a flipped byte in
// a node mask can corrupt its heap), so a file whose checksum does not match is refused before
// OpenVDB sees it.
constexpr const char* kChecksumKey = "hcsl_fnv1a64";

// Walks the parts of a .vdb whose lengths OpenVDB trusts (the header, metadata, grid
// descriptors and each grid's metadata and transform name) and checks every length and offset
// against the bytes there are. Throws IoError naming the file and the byte offset.
class VdbLayoutCheck {
 public:
  VdbLayoutCheck(const std::filesystem::path& path, const std::string& bytes)
      : m_path(path), m_bytes(bytes) {}

  void run() {
    const auto magic = read_pod<std::int64_t>("the OpenVDB magic number");
    if (magic != static_cast<std::int64_t>(openvdb::OPENVDB_MAGIC))
      fail(0, "not an OpenVDB file (no OpenVDB magic number at its start)");
    m_version = read_pod<std::uint32_t>("the file version");
    if (m_version < openvdb::OPENVDB_FILE_VERSION_SELECTIVE_COMPRESSION ||
        m_version > openvdb::OPENVDB_FILE_VERSION)
      fail(8, "unsupported OpenVDB file version " + std::to_string(m_version) + " (expected " +
                  std::to_string(openvdb::OPENVDB_FILE_VERSION_SELECTIVE_COMPRESSION) + " to " +
                  std::to_string(openvdb::OPENVDB_FILE_VERSION) + ")");
    skip(8, "the library version");
    const auto offsets = read_pod<char>("the grid-offsets flag");
    if (m_version < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
      skip(1, "the compression flag");
    skip(36, "the file's UUID");
    metadata("file metadata");
    m_grids_at = m_pos;
    const auto grids = read_pod<std::int32_t>("the grid count");
    if (grids < 0 || static_cast<std::size_t>(grids) > remaining() / kMinDescriptorBytes)
      fail(m_pos - 4, "grid count " + std::to_string(grids) + " cannot fit in the file");
    for (std::int32_t g = 0; g < grids; ++g) {
      const std::size_t at = m_pos;
      const std::string name = string("a grid name", kMaxNameBytes);
      const std::string where = "grid '" + bounded_text(name) + "'";
      std::string type = string("the type of " + where, kMaxNameBytes);
      if (type.size() > 10 && type.compare(type.size() - 10, 10, "_HalfFloat") == 0)
        type.resize(type.size() - 10);
      if (!openvdb::GridBase::isRegistered(type))
        fail(at, where + " has unknown grid type '" + bounded_text(type) + "'");
      const bool instance = !string("the instance parent of " + where, kMaxNameBytes).empty();
      const auto grid_pos = read_pod<std::int64_t>("the offsets of " + where);
      const auto block_pos = read_pod<std::int64_t>("the offsets of " + where);
      const auto end_pos = read_pod<std::int64_t>("the offsets of " + where);
      if (!offsets) return;  // a stream-written file: grids follow without offsets
      const auto size = static_cast<std::int64_t>(m_bytes.size());
      // An instance (a grid sharing another's tree) has metadata and a transform only: no blocks.
      const std::int64_t blocks = instance && block_pos == 0 ? end_pos : block_pos;
      if (grid_pos != static_cast<std::int64_t>(m_pos) || blocks < grid_pos || end_pos < blocks)
        fail(at, where + " has inconsistent offsets (grid " + std::to_string(grid_pos) +
                     ", blocks " + std::to_string(block_pos) + ", end " + std::to_string(end_pos) +
                     ")");
      if (end_pos > size)
        fail(at, "truncated: " + where + " ends at byte " + std::to_string(end_pos) +
                     " but the file has " + std::to_string(size) + " bytes");
      m_limit = static_cast<std::size_t>(blocks);  // the grid's header lies before its blocks
      if (m_version >= openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
        skip(4, "the compression flags of " + where);
      metadata("the metadata of " + where);
      (void)string("the transform type of " + where, kMaxNameBytes);
      m_limit = m_bytes.size();
      m_pos = static_cast<std::size_t>(end_pos);
    }
  }

 private:
  static constexpr std::size_t kMinDescriptorBytes = 3 * 4 + 3 * 8;
  static constexpr std::uint32_t kMaxNameBytes = 4096;
  static constexpr std::uint32_t kMaxMetadataBytes = 1u << 30;

  const std::filesystem::path& m_path;
  const std::string& m_bytes;
  std::size_t m_pos = 0;
  std::size_t m_limit = std::string::npos;
  std::uint32_t m_version = 0;

 public:
  // Where the grid count starts (what the checksum covers, to the end of the file), and where
  // the file metadata's 16 hex digits of kChecksumKey lie (npos when the file has none).
  std::size_t m_grids_at = 0;
  std::size_t m_checksum_at = std::string::npos;

 private:
  std::size_t limit() const { return std::min(m_limit, m_bytes.size()); }
  std::size_t remaining() const { return m_pos < limit() ? limit() - m_pos : 0; }

  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    throw IoError(m_path.string(),
                  "corrupt OpenVDB file at byte " + std::to_string(at) + ": " + what);
  }

  void skip(std::size_t n, const std::string& what) {
    if (n > remaining())
      fail(m_pos, "truncated: " + what + " needs " + std::to_string(n) + " bytes, " +
                      std::to_string(remaining()) + " remain");
    m_pos += n;
  }

  template <typename T>
  T read_pod(const std::string& what) {
    const std::size_t at = m_pos;
    skip(sizeof(T), what);
    T value;
    std::memcpy(&value, m_bytes.data() + at, sizeof(T));
    return value;
  }

  std::string string(const std::string& what, std::uint32_t max_bytes) {
    const auto length = read_pod<std::uint32_t>("the length of " + what);
    if (length > max_bytes || length > remaining())
      fail(m_pos - 4, what + " claims " + std::to_string(length) + " bytes (" +
                          std::to_string(remaining()) + " remain, at most " +
                          std::to_string(max_bytes) + " allowed)");
    std::string out = m_bytes.substr(m_pos, length);
    m_pos += length;
    return out;
  }

  void metadata(const std::string& what) {
    const auto count = read_pod<std::int32_t>("the entry count of the " + what);
    if (count < 0 || static_cast<std::size_t>(count) > remaining() / 12)
      fail(m_pos - 4, "the " + what + " claims " + std::to_string(count) + " entries");
    for (std::int32_t i = 0; i < count; ++i) {
      const std::string name = string("a name in the " + what, kMaxNameBytes);
      const std::string type = string("a type in the " + what, kMaxNameBytes);
      const auto bytes = read_pod<std::uint32_t>("a value size in the " + what);
      if (bytes > kMaxMetadataBytes || bytes > remaining())
        fail(m_pos - 4, "a value in the " + what + " claims " + std::to_string(bytes) + " bytes (" +
                            std::to_string(remaining()) + " remain)");
      if (what == "file metadata" && name == kChecksumKey && type == "string" && bytes == 16)
        m_checksum_at = m_pos;
      m_pos += bytes;
    }
  }
};

std::string format_mm(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

// Lengths in a .vdb: world units are mm, or a smaller unit when the voxel is tiny. OpenVDB
// refuses a linear map whose determinant h^3 is within 1e-15 of zero ("ArithmeticError"), so a
// voxel under 0.01 of the unit is written in um, nm or pm instead (recorded in the grid's
// "unit_of_length" metadata, which the reader honours).
struct LengthUnit {
  const char* name;
  double per_mm;
};
constexpr LengthUnit kUnits[] = {{"mm", 1.0}, {"um", 1e3}, {"nm", 1e6}, {"pm", 1e9}};

const LengthUnit& unit_for_voxel(double voxel_size_mm) {
  for (const LengthUnit& unit : kUnits)
    if (voxel_size_mm * unit.per_mm >= 1e-2) return unit;
  return kUnits[std::size(kUnits) - 1];
}

// The grid's voxel size in mm, from its transform and its unit_of_length (mm when absent).
double voxel_size_mm_of(const std::filesystem::path& path, const openvdb::FloatGrid& grid) {
  double per_mm = 1.0;
  if (auto unit = grid.getMetadata<openvdb::StringMetadata>("unit_of_length")) {
    const auto* known = std::find_if(std::begin(kUnits), std::end(kUnits),
                                     [&](const LengthUnit& u) { return unit->value() == u.name; });
    if (known == std::end(kUnits))
      throw ValueError(path.string() + ": grid '" + bounded_text(grid.getName()) +
                       "' has unit_of_length '" + bounded_text(unit->value()) +
                       "' (expected mm, um, nm or pm)");
    per_mm = known->per_mm;
  }
  return grid.voxelSize()[0] / per_mm;
}

openvdb::GridPtrVecPtr read_all(const std::filesystem::path& path) {
  ensure_initialized();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw IoError(path.string(), "file not found");
  if (!std::filesystem::is_regular_file(status))
    throw IoError(path.string(), "is not a regular file (expected an OpenVDB .vdb file)");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw IoError(path.string(), "cannot read its size: " + ec.message());
  if (size > kMaxVdbFileBytes)
    throw IoError(path.string(), "is " + std::to_string(size) +
                                     " bytes; hcsl reads .vdb files of at most " +
                                     std::to_string(kMaxVdbFileBytes) + " bytes");
  register_input(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path.string(), "cannot open for reading");
    bytes.resize(static_cast<std::size_t>(size));
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (in.gcount() != static_cast<std::streamsize>(size))
      throw IoError(path.string(), "read failed (the file changed while it was read?)");
  }
  VdbLayoutCheck layout(path, bytes);
  layout.run();
  if (layout.m_checksum_at != std::string::npos) {
    const std::string stored = bytes.substr(layout.m_checksum_at, 16);
    const std::string actual = hex64(fnv1a64(bytes.substr(layout.m_grids_at)));
    if (stored != actual)
      throw IoError(path.string(), "corrupt OpenVDB file: its checksum does not match (stored " +
                                       bounded_text(stored) + ", computed " + actual +
                                       "): it was damaged or changed after hcsl wrote it");
  }
  try {
    MemoryBuffer buffer(bytes.data(), bytes.size());
    std::istream in(&buffer);
    in.exceptions(std::ios::failbit | std::ios::badbit | std::ios::eofbit);
    openvdb::io::Stream stream(in, /*delayLoad=*/false);
    return stream.getGrids();
  } catch (const std::ios_base::failure&) {
    throw IoError(path.string(), "corrupt OpenVDB file: its data ends before the grids do");
  } catch (const std::bad_alloc&) {
    throw IoError(path.string(), "corrupt OpenVDB file: it asks for more memory than there is");
  } catch (const std::exception& e) {
    throw IoError(path.string(), "cannot read OpenVDB file: " + bounded_text(e.what()));
  }
}

}  // namespace

void write_vdb(const std::filesystem::path& path, const std::vector<NamedGrid>& grids,
               double voxel_size_mm) {
  ensure_initialized();
  openvdb::GridPtrVec out;
  for (const auto& named : grids) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName(named.name);
    // hcsl's voxel (i, j, k) covers [i h, (i+1) h]: its centre is at (i + 1/2) h in world units
    // (mm, or the smaller unit a tiny voxel needs).
    const LengthUnit& unit = unit_for_voxel(voxel_size_mm);
    const double h = voxel_size_mm * unit.per_mm;
    auto transform = openvdb::math::Transform::createLinearTransform(h);
    transform->postTranslate(openvdb::Vec3d(h / 2));
    grid->setTransform(transform);
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->insertMeta("unit_of_length", openvdb::StringMetadata(unit.name));
    grid->insertMeta("hcsl_voxels",
                     openvdb::Vec3IMetadata(openvdb::Vec3i(named.grid->size[0], named.grid->size[1],
                                                           named.grid->size[2])));
    auto accessor = grid->getAccessor();
    const DenseGrid& g = *named.grid;
    for (int k = 0; k < g.size[2]; ++k)
      for (int j = 0; j < g.size[1]; ++j)
        for (int i = 0; i < g.size[0]; ++i) {
          float v = g.at(i, j, k);
          if (v != 0.0f) accessor.setValue(openvdb::Coord(i, j, k), v);
        }
    out.push_back(grid);
  }
  openvdb::MetaMap file_meta;
  file_meta.insertMeta(kChecksumKey, openvdb::StringMetadata(std::string(16, '0')));
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    int write_errno = 0;
    try {
      errno = 0;
      openvdb::io::File file(tmp.string());
      file.write(out, file_meta);
      file.close();
      write_errno = errno;
    } catch (const std::exception& e) {
      throw IoError(path.string(),
                    std::string("cannot write OpenVDB file: ") + bounded_text(e.what()));
    }
    // Fill in the checksum placeholder.
    std::fstream io(tmp, std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(io)), std::istreambuf_iterator<char>());
    VdbLayoutCheck layout(path, bytes);
    try {
      layout.run();  // OpenVDB does not check its writes: a full disk shows up here
    } catch (const IoError&) {
      throw IoError(path.string(),
                    std::string("write failed: the file written is incomplete") +
                        (write_errno ? std::string(" (") + std::strerror(write_errno) + ")"
                                     : std::string(" (is the disk full?)")));
    }
    if (!io || layout.m_checksum_at == std::string::npos)
      throw IoError(path.string(), "cannot write OpenVDB file: its checksum could not be placed");
    const std::string sum = hex64(fnv1a64(bytes.substr(layout.m_grids_at)));
    io.clear();
    io.seekp(static_cast<std::streamoff>(layout.m_checksum_at));
    io.write(sum.data(), 16);
    io.close();
    if (!io) throw IoError(path.string(), std::string("write failed: ") + std::strerror(errno));
  });
}

VdbGridInfo vdb_grid_info(const std::filesystem::path& path, const std::string& name) {
  auto grids = read_all(path);
  for (const auto& grid : *grids) {
    if (grid->getName() != name) continue;
    auto fgrid = openvdb::gridPtrCast<openvdb::FloatGrid>(grid);
    if (!fgrid) break;
    VdbGridInfo info;
    info.voxel_size_mm = voxel_size_mm_of(path, *fgrid);
    auto meta = fgrid->getMetadata<openvdb::Vec3IMetadata>("hcsl_voxels");
    if (meta) {
      info.voxels = {meta->value()[0], meta->value()[1], meta->value()[2]};
    } else {
      auto box = fgrid->evalActiveVoxelBoundingBox();
      for (int a = 0; a < 3; ++a) info.voxels[a] = std::max(1, box.max()[a] + 1);
    }
    return info;
  }
  throw ValueError(path.string() + ": no float grid named '" + name + "'");
}

std::vector<std::string> vdb_grid_names(const std::filesystem::path& path) {
  std::vector<std::string> names;
  auto grids = read_all(path);  // keep the pointer alive across the loop
  for (const auto& grid : *grids) names.push_back(grid->getName());
  return names;
}

DenseGrid read_vdb_grid(const std::filesystem::path& path, const std::string& name,
                        std::array<int, 3> voxels, double voxel_size_mm) {
  auto grids = read_all(path);
  openvdb::FloatGrid::Ptr found;
  std::string available;
  for (const auto& grid : *grids) {
    available += (available.empty() ? "'" : ", '") + grid->getName() + "' (" + grid->type() + ")";
    if (grid->getName() == name) found = openvdb::gridPtrCast<openvdb::FloatGrid>(grid);
  }
  if (!found)
    throw ValueError(path.string() + ": no float grid named '" + name + "' (the file has " +
                     (available.empty() ? std::string("no grids") : available) + ")");
  double file_voxel = voxel_size_mm_of(path, *found);
  if (std::fabs(file_voxel - voxel_size_mm) > 1e-6 * voxel_size_mm)
    throw ValueError(path.string() + ": grid '" + name + "' has voxel size " +
                     format_mm(file_voxel) + " mm, the scene expects " + format_mm(voxel_size_mm) +
                     " mm");
  DenseGrid dense(voxels);
  std::size_t outside = 0;
  for (auto it = found->cbeginValueOn(); it; ++it) {
    openvdb::CoordBBox box;
    it.getBoundingBox(box);
    for (auto c = box.begin(); c; ++c) {
      const auto& ijk = *c;
      if (ijk.x() < 0 || ijk.y() < 0 || ijk.z() < 0 || ijk.x() >= voxels[0] ||
          ijk.y() >= voxels[1] || ijk.z() >= voxels[2]) {
        ++outside;
        continue;
      }
      dense.at(ijk.x(), ijk.y(), ijk.z()) = *it;
    }
  }
  if (outside)
    log_warning(path.string() + ": grid '" + name + "' has " + std::to_string(outside) +
                " active voxels outside the scene's volume; they are ignored");
  return dense;
}

}  // namespace hcsl::scene
