#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>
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

// -- the temporaries of this process ---------------------------------------------------------
// Staging directories and temporary files that exist now, each with the user's path it stands
// for. Removed by the signal watcher; used to name the user's path in errors.
std::mutex g_live_mutex;
std::map<fs::path, fs::path> g_live;

void add_live(const fs::path& tmp, const fs::path& final_path);
void remove_live(const fs::path& tmp) {
  std::lock_guard<std::mutex> lock(g_live_mutex);
  g_live.erase(tmp);
}

// The live temporaries, the longest (innermost) first, so that a temporary file inside a
// staging directory is matched before the directory.
std::vector<std::pair<fs::path, fs::path>> live_innermost_first() {
  std::lock_guard<std::mutex> lock(g_live_mutex);
  std::vector<std::pair<fs::path, fs::path>> out(g_live.begin(), g_live.end());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.first.native().size() > b.first.native().size();
  });
  return out;
}

// `p` with a live temporary's prefix replaced by the user's path it stands for.
fs::path user_path(const fs::path& p) {
  for (const auto& [tmp, final_path] : live_innermost_first()) {
    auto [t, p_it] = std::mismatch(tmp.begin(), tmp.end(), p.begin(), p.end());
    if (t != tmp.end()) continue;
    fs::path out = final_path;
    for (; p_it != p.end(); ++p_it) out /= *p_it;
    return out;
  }
  return p;
}

// `text` with every live temporary's name replaced by the user's path.
std::string user_text(std::string text) {
  for (const auto& [tmp, final_path] : live_innermost_first()) {
    const std::string from = tmp.string(), to = final_path.string();
    for (std::size_t at = text.find(from); at != std::string::npos;
         at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
  }
  return text;
}

// -- signals ---------------------------------------------------------------------------------
int g_signal_pipe[2] = {-1, -1};
std::atomic<int> g_signal{0};

// Async-signal-safe: an atomic exchange, write(2), and on a second signal signal(2)/raise(3).
extern "C" void hcsl_on_signal(int sig) {
  int expected = 0;
  if (!g_signal.compare_exchange_strong(expected, sig)) {
    ::signal(sig, SIG_DFL);  // a second signal while cleaning up: end now
    ::raise(sig);
    return;
  }
  const unsigned char byte = static_cast<unsigned char>(sig);
  const ssize_t written = ::write(g_signal_pipe[1], &byte, 1);
  (void)written;
}

// Waits for the handler's byte, removes this process's temporaries (holding the lock, so no
// commit is half done), then ends the process with the same signal.
void signal_watcher() {
  unsigned char byte = 0;
  for (;;) {
    const ssize_t n = ::read(g_signal_pipe[0], &byte, 1);
    if (n == 1) break;
    if (n < 0 && errno == EINTR) continue;
    return;
  }
  const int sig = byte;
  // Never released: the process ends below. Holding it, no new temporary can be registered, so
  // no new file appears (a worker still writing an open file only refills an unlinked inode);
  // a few passes catch a directory entry that raced in before the lock.
  g_live_mutex.lock();
  for (int pass = 0; pass < 5; ++pass) {
    bool left = false;
    for (const auto& entry : g_live) {
      std::error_code ec;
      fs::remove_all(entry.first, ec);
      left = left || fs::exists(fs::symlink_status(entry.first, ec));
    }
    if (!left) break;
  }
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(sig);
  ::_exit(128 + sig);
}

// Installed on the first temporary. A signal the process ignores (nohup, a background job) or
// that someone else handles is left as it is.
void install_signal_cleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (::pipe2(g_signal_pipe, O_CLOEXEC) != 0) return;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0) continue;
      if ((old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = hcsl_on_signal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESTART;
      ::sigaction(sig, &sa, nullptr);
    }
    std::thread(signal_watcher).detach();
  });
}

void add_live(const fs::path& tmp, const fs::path& final_path) {
  install_signal_cleanup();
  std::lock_guard<std::mutex> lock(g_live_mutex);
  g_live[tmp] = final_path;
}

// -- the inputs of this run -----------------------------------------------------------------
std::mutex g_inputs_mutex;
int g_input_scopes = 0;
std::set<fs::path> g_inputs;  // absolute, lexically normal

// -- what an output may replace ---------------------------------------------------------------
std::string host_name() {
  char buffer[256] = {};
  if (::gethostname(buffer, sizeof buffer - 1) != 0) return "unknown";
  return buffer;
}

std::string marker_text() {
  return "hcsl output directory\nhost: " + host_name() + "\n";
}

bool has_marker(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(fs::symlink_status(dir / kOutputMarker, ec));
}

[[noreturn]] void throw_empty_path(const char* expected) {
  throw IoError("''", std::string("the output path is empty (expected ") + expected + ")");
}

// Throws unless a file output may replace what is at `path` now.
void check_file_target(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (fs::is_symlink(st))
    throw IoError(path.string(),
                  "is a symbolic link; hcsl neither follows nor replaces links with its outputs "
                  "(give the real path or another name)");
  if (fs::is_directory(st))
    throw IoError(path.string(), "is a directory; a file output replaces only a regular file");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw IoError(path.string(),
                  "is not a regular file (a device, FIFO or socket); hcsl replaces only regular "
                  "files with its outputs");
  check_not_an_input(path, /*directory=*/false);
}

// Throws unless a directory output may replace what is at `path` now.
void check_directory_target(const fs::path& path, bool overwrite) {
  const std::string name = path.string();
  check_not_an_input(path, /*directory=*/true);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (!fs::exists(st)) return;
  if (fs::is_symlink(st))
    throw IoError(name,
                  "is a symbolic link; hcsl neither follows nor replaces links with its outputs "
                  "(give the real path or another name)");
  if (!fs::is_directory(st))
    throw IoError(name, std::string("is ") +
                            (fs::is_regular_file(st) ? "a file" : "not a regular file") +
                            ", not a directory hcsl wrote; hcsl replaces only its own output "
                            "directories (remove it yourself or choose another name)");
  if (fs::is_empty(path, ec)) return;
  if (!overwrite)
    throw IoError(name,
                  "already exists; pass --overwrite to replace it or choose another directory");
  if (!has_marker(path))
    throw IoError(name, std::string("is not a directory hcsl wrote (it has no ") + kOutputMarker +
                            " marker); hcsl replaces only its own output directories (remove it "
                            "yourself or choose another name)");
}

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

// The pid in a temporary name ".<name>.tmp-<pid>-<n>", or -1.
long temporary_owner(const std::string& name) {
  if (name.size() < 2 || name[0] != '.') return -1;
  const std::size_t tag = name.rfind(".tmp-");
  if (tag == std::string::npos || tag < 2) return -1;
  const std::size_t dash = name.find('-', tag + 5);
  if (dash == std::string::npos || dash == tag + 5 || dash + 1 == name.size()) return -1;
  long pid = 0;
  for (std::size_t i = tag + 5; i < dash; ++i) {
    if (name[i] < '0' || name[i] > '9' || pid > 1'000'000'000) return -1;
    pid = pid * 10 + (name[i] - '0');
  }
  for (std::size_t i = dash + 1; i < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return -1;
  return pid;
}

bool process_alive(long pid) {
  if (pid <= 0) return true;  // not a pid we can judge: keep
  if (pid == static_cast<long>(::getpid())) return true;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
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

// -- inputs ------------------------------------------------------------------------------------

RunInputs::RunInputs() {
  std::lock_guard<std::mutex> lock(g_inputs_mutex);
  ++g_input_scopes;
}

RunInputs::~RunInputs() {
  std::lock_guard<std::mutex> lock(g_inputs_mutex);
  if (--g_input_scopes == 0) g_inputs.clear();
}

void register_input(const fs::path& path) {
  std::lock_guard<std::mutex> lock(g_inputs_mutex);
  if (g_input_scopes == 0) return;
  std::error_code ec;
  fs::path absolute = fs::absolute(path, ec);
  if (ec) return;
  g_inputs.insert(absolute.lexically_normal());
}

void check_not_an_input(const fs::path& target, bool directory) {
  std::vector<fs::path> inputs;
  {
    std::lock_guard<std::mutex> lock(g_inputs_mutex);
    inputs.assign(g_inputs.begin(), g_inputs.end());
  }
  if (inputs.empty()) return;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(target, ec))) return;
  for (const fs::path& input : inputs) {
    if (fs::equivalent(input, target, ec))
      throw IoError(target.string(),
                    "is an input of this run; hcsl never replaces its own inputs "
                    "(choose another output)");
    if (!directory) continue;
    for (fs::path p = input.parent_path(); !p.empty(); p = p.parent_path()) {
      if (fs::equivalent(p, target, ec))
        throw IoError(target.string(), "holds an input of this run (" + input.string() +
                                           "); hcsl never replaces its own inputs (choose "
                                           "another output)");
      if (p == p.parent_path()) break;
    }
  }
}

// -- stale staging -----------------------------------------------------------------------------

int remove_stale_staging(const fs::path& parent) {
  int removed = 0;
  std::error_code ec;
  const fs::path dir = parent.empty() ? fs::path(".") : parent;
  fs::directory_iterator it(dir, ec), end;
  if (ec) return 0;
  const std::string host = "host: " + host_name() + "\n";
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const fs::path entry = it->path();
    const long pid = temporary_owner(entry.filename().string());
    if (pid < 0 || process_alive(pid)) continue;
    std::error_code sec;
    if (!fs::is_directory(fs::symlink_status(entry, sec))) continue;
    if (has_marker(entry)) {
      std::ifstream marker(entry / kOutputMarker);
      std::stringstream text;
      text << marker.rdbuf();
      if (text.str().find(host) == std::string::npos) continue;  // another host's, maybe alive
    }
    if (fs::remove_all(entry, sec) != static_cast<std::uintmax_t>(-1) && !sec) ++removed;
  }
  return removed;
}

// -- files -------------------------------------------------------------------------------------

void write_atomically(const fs::path& path, const std::function<void(const fs::path& tmp)>& write) {
  if (path.empty()) throw_empty_path("a file name");
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw IoError(user_path(path).string(),
                  "directory '" + user_path(dir).string() + "' does not exist");
  }
  check_file_target(path);
  const fs::path tmp = temporary_sibling(path);
  add_live(tmp, user_path(path));
  auto discard = [&] {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    remove_live(tmp);
  };
  try {
    write(tmp);
    check_file_target(path);  // again: it may have changed while we wrote
  } catch (const IoError& e) {
    // Name the user's path, not the temporary or the staging directory it lies in.
    const std::string what = e.what(), prefix = e.path() + ": ";
    std::string message = what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
    IoError renamed(user_path(e.path()).string(), user_text(message));
    discard();
    throw renamed;
  } catch (...) {
    discard();
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string user = user_path(path).string();
    discard();
    throw IoError(user, "cannot rename temporary file into place: " + ec.message());
  }
  remove_live(tmp);
}

void write_text_file(const fs::path& path, const std::string& text) {
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw IoError(path.string(), std::string("cannot open for writing: ") + std::strerror(errno));
    errno = 0;
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out)
      throw IoError(path.string(), std::string("write failed") +
                                       (errno ? std::string(": ") + std::strerror(errno) : ""));
  });
}

std::string read_text_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string(), "file not found");
  if (fs::is_directory(path, ec)) throw IoError(path.string(), "is a directory, not a file");
  register_input(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string(), "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(path.string(), "read failed");
  return ss.str();
}

// -- directories -------------------------------------------------------------------------------

StagedDirectory::StagedDirectory(fs::path final_path, bool overwrite)
    : m_final(std::move(final_path)), m_overwrite(overwrite) {
  if (m_final.empty()) throw_empty_path("a directory name");
  if (!m_final.has_filename()) m_final = m_final.parent_path();  // "out/" -> "out"
  const std::string name = m_final.string();
  check_directory_target(m_final, m_overwrite);
  std::error_code ec;
  const fs::path parent = m_final.parent_path();
  std::vector<fs::path> created = parent.empty() ? std::vector<fs::path>{} : missing_dirs(parent);
  if (!created.empty()) {
    fs::create_directories(parent, ec);
    if (ec) {
      remove_empty_dirs(created);
      throw IoError(name,
                    "cannot create parent directory '" + parent.string() + "': " + ec.message());
    }
  } else {
    remove_stale_staging(parent);
  }
  m_staging = temporary_sibling(m_final);
  add_live(m_staging, m_final);
  fs::create_directory(m_staging, ec);
  if (!ec) {
    std::ofstream marker(m_staging / kOutputMarker, std::ios::binary);
    marker << marker_text();
    marker.close();
    if (!marker) ec = std::make_error_code(std::errc::io_error);
  }
  if (ec) {
    std::error_code ignored;
    fs::remove_all(m_staging, ignored);
    remove_live(m_staging);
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
    remove_live(m_staging);
    remove_empty_dirs(created);
  } catch (...) {
    // A destructor must not throw; leftovers are the best we can do here.
  }
}

void StagedDirectory::commit() {
  if (m_committed) return;
  const std::string name = m_final.string();
  check_directory_target(m_final, m_overwrite);  // again: inputs are read by now
  std::error_code ec;
  // The lock keeps the signal watcher out while the result changes places.
  std::unique_lock<std::mutex> lock(g_live_mutex);
  const bool exists = fs::exists(fs::symlink_status(m_final, ec));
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
    g_live.erase(m_staging);
    g_live[old] = old;  // the old result: removed below, or by the watcher on a signal
    lock.unlock();
    fs::remove_all(old, ec);  // A leftover here is harmless; the result is in place.
    remove_live(old);
  } else {
    fs::rename(m_staging, m_final, ec);
    if (ec) {
      const std::string hint = exists ? " (it already exists; pass --overwrite)" : "";
      throw IoError(name, "cannot rename staging directory into place: " + ec.message() + hint);
    }
    m_committed = true;
    g_live.erase(m_staging);
  }
  take_created_parents(this);  // The created parents now hold the result; keep them.
}

}  // namespace hcsl
