#include "core/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include "core/errors.hpp"

namespace fs = std::filesystem;

namespace hcsl {
namespace {

std::atomic<unsigned long> g_tmp_counter{0};

// Parent directories a StagedDirectory created itself, deepest first, keyed by the object.
// The header's layout is fixed, so this bookkeeping lives here rather than in a member.
std::mutex g_created_mutex;
std::map<const StagedDirectory*, std::vector<fs::path>> g_created_parents;

// Removes `dirs` (deepest first) if they are empty; errors are ignored.
void remove_empty_dirs(const std::vector<fs::path>& dirs) noexcept {
  for (const fs::path& dir : dirs) {
    std::error_code ec;
    fs::remove(dir, ec);  // Fails harmlessly on a non-empty directory.
  }
}

std::vector<fs::path> take_created_parents(const StagedDirectory* owner) {
  std::lock_guard<std::mutex> lock(g_created_mutex);
  std::vector<fs::path> dirs;
  auto it = g_created_parents.find(owner);
  if (it != g_created_parents.end()) {
    dirs = std::move(it->second);
    g_created_parents.erase(it);
  }
  return dirs;
}

// Ancestors of `dir` that do not exist yet, deepest first.
std::vector<fs::path> missing_dirs(const fs::path& dir) {
  std::vector<fs::path> missing;
  for (fs::path p = dir; !p.empty(); p = p.parent_path()) {
    std::error_code ec;
    if (fs::exists(p, ec)) break;
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  return missing;
}

}  // namespace

fs::path temporary_sibling(const fs::path& path) {
  fs::path p = path;
  if (!p.has_filename()) p = p.parent_path();  // "out/" -> "out"
  const unsigned long n = g_tmp_counter.fetch_add(1);
  // Built by appending: "lit" + std::string trips GCC 12's bogus -Wrestrict at -O2.
  std::string name = ".";
  name += p.filename().string();
  name += ".tmp-";
  name += std::to_string(static_cast<long>(::getpid()));
  name += '-';
  name += std::to_string(n);
  return p.parent_path() / name;
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path& tmp)>& write) {
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw IoError(path.string(), "directory '" + dir.string() + "' does not exist");
  }
  const fs::path tmp = temporary_sibling(path);
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw IoError(path.string(), "cannot rename temporary file into place: " + ec.message());
  }
}

void write_text_file(const fs::path& path, const std::string& text) {
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path.string(), "cannot open for writing");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) throw IoError(path.string(), "write failed");
  });
}

std::string read_text_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string(), "file not found");
  if (fs::is_directory(path, ec)) throw IoError(path.string(), "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string(), "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(path.string(), "read failed");
  return ss.str();
}

StagedDirectory::StagedDirectory(fs::path final_path, bool overwrite)
    : m_final(std::move(final_path)), m_overwrite(overwrite) {
  if (!m_final.has_filename()) m_final = m_final.parent_path();  // "out/" -> "out"
  const std::string name = m_final.string();
  std::error_code ec;
  if (!m_overwrite && fs::exists(m_final, ec)) {
    const bool empty_dir = fs::is_directory(m_final, ec) && fs::is_empty(m_final, ec);
    if (!empty_dir) {
      throw IoError(name,
                    "already exists; pass --overwrite to replace it or choose another "
                    "directory");
    }
  }
  const fs::path parent = m_final.parent_path();
  std::vector<fs::path> created = parent.empty() ? std::vector<fs::path>{} : missing_dirs(parent);
  if (!created.empty()) {
    fs::create_directories(parent, ec);
    if (ec) {
      remove_empty_dirs(created);
      throw IoError(name,
                    "cannot create parent directory '" + parent.string() + "': " + ec.message());
    }
  }
  m_staging = temporary_sibling(m_final);
  fs::create_directory(m_staging, ec);
  if (ec) {
    remove_empty_dirs(created);
    throw IoError(name,
                  "cannot create staging directory '" + m_staging.string() + "': " + ec.message());
  }
  if (!created.empty()) {
    std::lock_guard<std::mutex> lock(g_created_mutex);
    g_created_parents[this] = std::move(created);
  }
}

StagedDirectory::~StagedDirectory() {
  try {
    const std::vector<fs::path> created = take_created_parents(this);
    if (m_committed) return;
    std::error_code ec;
    fs::remove_all(m_staging, ec);
    remove_empty_dirs(created);
  } catch (...) {
    // A destructor must not throw; leftovers are the best we can do here.
  }
}

void StagedDirectory::commit() {
  if (m_committed) return;
  const std::string name = m_final.string();
  std::error_code ec;
  const bool exists = fs::exists(m_final, ec);
  if (m_overwrite && exists) {
    // Move the old result aside first so the final name is never half-replaced.
    const fs::path old = temporary_sibling(m_final);
    fs::rename(m_final, old, ec);
    if (ec) throw IoError(name, "cannot move the existing result aside: " + ec.message());
    fs::rename(m_staging, m_final, ec);
    if (ec) {
      std::error_code ignored;
      fs::rename(old, m_final, ignored);  // Put the old result back.
      throw IoError(name, "cannot rename staging directory into place: " + ec.message());
    }
    m_committed = true;
    fs::remove_all(old, ec);  // A leftover here is harmless; the result is in place.
  } else {
    fs::rename(m_staging, m_final, ec);
    if (ec) {
      const std::string hint = exists ? " (it already exists; pass --overwrite)" : "";
      throw IoError(name, "cannot rename staging directory into place: " + ec.message() + hint);
    }
    m_committed = true;
  }
  take_created_parents(this);  // The created parents now hold the result; keep them.
}

}  // namespace hcsl
