// Writes that never leave a half-written result behind and never replace what is not theirs.
//
// A file is written under a temporary name in the same directory and renamed into place; a
// directory is staged under a temporary name and renamed into place only when complete
// (StagedDirectory). Temporary names are "<dir>/.<name>.tmp-<pid>-<counter>".
//
// What an output may replace (anything else is an IoError naming the path, nothing is written):
//   - a file output: nothing, or a regular file. Never a symbolic link (not followed either),
//     a device node, FIFO, socket or directory.
//   - a directory output: nothing, an empty directory, or (with overwrite) a directory hcsl
//     wrote: one holding the marker file kOutputMarker at its top. Never a symbolic link, a
//     file, or a directory of someone else's.
//   - never an input of the same run: while a RunInputs scope is alive, every file read through
//     read_text_file, ConfigNode::load_file or the .vdb reader is registered, and an output that
//     is (std::filesystem::equivalent) or, for a directory, contains a registered input is
//     refused.
//
// Faults: on SIGINT, SIGTERM or SIGHUP the staging directories and temporary files of this
// process are removed and the signal is re-raised (the process ends as the signal says). A
// signal handler only writes the signal number to a pipe (async-signal-safe); a watcher thread
// does the removal. kill -9 cannot be caught: the next StagedDirectory in the same parent removes
// staging directories whose owner process is no longer alive on this host.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace hcsl {

// The marker file at the top of every directory a StagedDirectory wrote. Its text names hcsl and
// the host that wrote it.
inline constexpr const char* kOutputMarker = ".hcsl-output";

// Temporary sibling name for `path`: "<dir>/.<name>.tmp-<pid>-<counter>".
std::filesystem::path temporary_sibling(const std::filesystem::path& path);

// Calls write(tmp) with a temporary path in the same directory, then renames tmp to `path`.
// If write throws, tmp is removed and the exception propagates; an IoError from it is re-thrown
// naming the user's path (the final one, not the temporary or staging one). Throws IoError when
// `path` is empty, the directory does not exist, `path` may not be replaced (see above) or the
// rename fails.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

// Writes a text file atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);
// Reads a whole text file (and registers it as an input of the run). Throws IoError.
std::string read_text_file(const std::filesystem::path& path);

// While one is alive, register_input records the files read; outputs may not replace them.
// The hcsl commands open one per run (tools/global_scope.hpp). Scopes nest; the registry is
// cleared when the outermost one ends.
class RunInputs {
 public:
  RunInputs();
  ~RunInputs();
  RunInputs(const RunInputs&) = delete;
  RunInputs& operator=(const RunInputs&) = delete;
};

// Records `path` as an input of the current run (no-op outside a RunInputs scope).
void register_input(const std::filesystem::path& path);

// Throws IoError(target, ...) when `target` is a registered input or (directory = true) a
// directory holding one.
void check_not_an_input(const std::filesystem::path& target, bool directory);

// Removes, from `parent`, staging directories ".<name>.tmp-<pid>-<n>" left by processes that are
// no longer alive on this host (killed with -9, say). Returns how many it removed. Leaves alone
// anything that is not a directory, whose pid is alive (or this process), and whose marker names
// another host. Errors are ignored: this is housekeeping.
int remove_stale_staging(const std::filesystem::path& parent);

// A directory built under a temporary name beside `final_path` and renamed into place by
// commit(). If destroyed without commit() (an exception, say), the staging directory is removed.
// With overwrite = false an existing non-empty final_path is an IoError raised by the
// constructor; with overwrite = true it is replaced at commit() if hcsl wrote it (kOutputMarker).
// The constructor checks what it may replace (see above) and the commit checks again.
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
