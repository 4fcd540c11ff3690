// Writes that never leave a half-written result behind: a file is written under a temporary
// name in the same directory and renamed into place; a directory is staged under a temporary
// name and renamed into place only when complete (StagedDirectory).
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace hcsl {

// Temporary sibling name for `path`: "<dir>/.<name>.tmp-<pid>-<counter>".
std::filesystem::path temporary_sibling(const std::filesystem::path& path);

// Calls write(tmp) with a temporary path in the same directory, then renames tmp to `path`.
// If write throws, tmp is removed and the exception propagates. Throws IoError when the
// directory does not exist or the rename fails.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

// Writes a text file atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);
// Reads a whole text file. Throws IoError.
std::string read_text_file(const std::filesystem::path& path);

// A directory built under a temporary name beside `final_path` and renamed into place by
// commit(). If destroyed without commit() (an exception, say), the staging directory is removed.
// With overwrite = false an existing non-empty final_path is an IoError raised by the
// constructor; with overwrite = true it is replaced at commit().
class StagedDirectory {
 public:
  StagedDirectory(std::filesystem::path final_path, bool overwrite);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  // Where to write the content now.
  const std::filesystem::path& staging() const { return m_staging; }
  const std::filesystem::path& final_path() const { return m_final; }
  void commit();

 private:
  std::filesystem::path m_final;
  std::filesystem::path m_staging;
  bool m_overwrite;
  bool m_committed = false;
};

}  // namespace hcsl
