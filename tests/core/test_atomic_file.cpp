#include <doctest/doctest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <functional>

#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;

using hcsl::test::TempDir;

namespace {

void touch(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

struct WriterFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

TEST_CASE("temporary_sibling is a hidden, unique name in the same directory") {
  const fs::path a = hcsl::temporary_sibling("/some/dir/out.exr");
  const fs::path b = hcsl::temporary_sibling("/some/dir/out.exr");
  CHECK(a.parent_path() == fs::path("/some/dir"));
  const std::string prefix = ".out.exr.tmp-" + std::to_string(::getpid()) + "-";
  CHECK(a.filename().string().rfind(prefix, 0) == 0);
  CHECK(a != b);
  CHECK(hcsl::temporary_sibling("run/").parent_path().empty());
  CHECK(hcsl::temporary_sibling("run/").filename().string().rfind(".run.tmp-", 0) == 0);
}

TEST_CASE("text files round trip and replace atomically") {
  TempDir dir;
  const fs::path path = dir.path / "notes.txt";
  const std::string text = std::string("line 1\nline 2\n") + '\0' + "binary\xff";
  hcsl::write_text_file(path, text);
  CHECK(hcsl::read_text_file(path) == text);
  hcsl::write_text_file(path, "short");
  CHECK(hcsl::read_text_file(path) == "short");
  CHECK(dir.entries() == std::vector<std::string>{"notes.txt"});

  const fs::path missing = dir.path / "missing.txt";
  try {
    hcsl::read_text_file(missing);
    FAIL("expected IoError");
  } catch (const hcsl::IoError& e) {
    CHECK(std::string(e.what()) == missing.string() + ": file not found");
    CHECK(e.path() == missing.string());
  }
}

TEST_CASE("write_atomically into a missing directory throws and creates nothing") {
  TempDir dir;
  const fs::path path = dir.path / "missing" / "out.txt";
  bool called = false;
  try {
    hcsl::write_atomically(path, [&](const fs::path&) { called = true; });
    FAIL("expected IoError");
  } catch (const hcsl::IoError& e) {
    const std::string what = e.what();
    CHECK(what.find(path.string()) != std::string::npos);
    CHECK(what.find("does not exist") != std::string::npos);
  }
  CHECK(!called);
  CHECK(dir.entries().empty());
}

TEST_CASE("a writer that throws leaves neither the file nor its temporary") {
  TempDir dir;
  const fs::path path = dir.path / "out.txt";
  fs::path seen_tmp;
  CHECK_THROWS_AS(hcsl::write_atomically(path,
                                         [&](const fs::path& tmp) {
                                           seen_tmp = tmp;
                                           touch(tmp, "half written");
                                           throw WriterFailed("disk on fire");
                                         }),
                  WriterFailed);
  CHECK(seen_tmp.parent_path() == dir.path);
  CHECK(!fs::exists(seen_tmp));
  CHECK(dir.entries().empty());

  // An existing file survives a failed rewrite untouched.
  hcsl::write_text_file(path, "old");
  CHECK_THROWS_AS(hcsl::write_atomically(path,
                                         [&](const fs::path& tmp) {
                                           touch(tmp, "new");
                                           throw WriterFailed("again");
                                         }),
                  WriterFailed);
  CHECK(hcsl::read_text_file(path) == "old");
  CHECK(dir.entries() == std::vector<std::string>{"out.txt"});

  // A writer that writes nothing: the rename fails with an IoError.
  CHECK_THROWS_AS(hcsl::write_atomically(dir.path / "none.txt", [](const fs::path&) {}),
                  hcsl::IoError);
  CHECK(dir.entries() == std::vector<std::string>{"out.txt"});
}

TEST_CASE("StagedDirectory destroyed without commit leaves nothing, created parents included") {
  TempDir dir;
  const fs::path final_path = dir.path / "a" / "b" / "run";
  fs::path staging;
  try {
    hcsl::StagedDirectory staged(final_path, false);
    staging = staged.staging();
    CHECK(staging.parent_path() == final_path.parent_path());
    CHECK(fs::is_directory(staging));
    CHECK(!fs::exists(final_path));
    touch(staging / "frame.txt", "partial");
    fs::create_directory(staging / "sub");
    touch(staging / "sub" / "x.txt", "x");
    throw WriterFailed("simulated failure");
  } catch (const WriterFailed&) {
  }
  CHECK(!fs::exists(staging));
  CHECK(dir.entries().empty());

  // A parent that existed before is kept; only the ones created are removed.
  fs::create_directory(dir.path / "keep");
  { hcsl::StagedDirectory staged(dir.path / "keep" / "new" / "run", false); }
  CHECK(dir.entries() == std::vector<std::string>{"keep"});
  CHECK(fs::is_empty(dir.path / "keep"));
}

TEST_CASE("StagedDirectory commit renames the staged content into place") {
  TempDir dir;
  const fs::path final_path = dir.path / "out" / "run";
  {
    hcsl::StagedDirectory staged(final_path, false);
    CHECK(staged.final_path() == final_path);
    touch(staged.staging() / "result.txt", "done");
    staged.commit();
    CHECK(!fs::exists(staged.staging()));
  }
  CHECK(hcsl::read_text_file(final_path / "result.txt") == "done");
  CHECK(dir.entries() == std::vector<std::string>{"out"});
  std::vector<std::string> out_entries;
  for (const auto& e : fs::directory_iterator(dir.path / "out")) {
    out_entries.push_back(e.path().filename());
  }
  CHECK(out_entries == std::vector<std::string>{"run"});

  // An existing empty directory is not in the way.
  const fs::path empty = dir.path / "empty";
  fs::create_directory(empty);
  {
    hcsl::StagedDirectory staged(empty, false);
    touch(staged.staging() / "f.txt", "f");
    staged.commit();
  }
  CHECK(hcsl::read_text_file(empty / "f.txt") == "f");
}

TEST_CASE("StagedDirectory refuses an existing target unless told to overwrite") {
  TempDir dir;
  const fs::path final_path = dir.path / "run";
  fs::create_directory(final_path);
  touch(final_path / "old.txt", "old");
  try {
    hcsl::StagedDirectory staged(final_path, false);
    FAIL("expected IoError");
  } catch (const hcsl::IoError& e) {
    const std::string what = e.what();
    CHECK(what.find(final_path.string()) != std::string::npos);
    CHECK(what.find("--overwrite") != std::string::npos);
  }
  const fs::path file_target = dir.path / "file";
  touch(file_target, "a file");
  CHECK_THROWS_AS(hcsl::StagedDirectory(file_target, false), hcsl::IoError);
  CHECK(dir.entries().size() == 2);  // Nothing staged.
  CHECK(hcsl::read_text_file(final_path / "old.txt") == "old");

  // Not hcsl's (no marker): refused even with overwrite.
  CHECK_THROWS_WITH_AS(hcsl::StagedDirectory(final_path, true),
                       (final_path.string() + ": is not a directory hcsl wrote (it has no "
                                              ".hcsl-output marker); hcsl replaces only its own "
                                              "output directories (remove it yourself or choose "
                                              "another name)")
                           .c_str(),
                       hcsl::IoError);
  touch(final_path / hcsl::kOutputMarker, "hcsl output directory\n");
  {
    hcsl::StagedDirectory staged(final_path, true);
    touch(staged.staging() / "new.txt", "new");
    CHECK(fs::exists(final_path / "old.txt"));  // Untouched until commit.
    staged.commit();
  }
  CHECK(!fs::exists(final_path / "old.txt"));
  CHECK(hcsl::read_text_file(final_path / "new.txt") == "new");
  CHECK(dir.entries().size() == 2);  // run and file; the old result is gone.

  // Overwrite without commit keeps the old result.
  { hcsl::StagedDirectory staged(final_path, true); }
  CHECK(hcsl::read_text_file(final_path / "new.txt") == "new");
  CHECK(dir.entries().size() == 2);
}

TEST_CASE("StagedDirectory commit fails cleanly when the target appears meanwhile") {
  TempDir dir;
  const fs::path final_path = dir.path / "run";
  {
    hcsl::StagedDirectory staged(final_path, false);
    touch(staged.staging() / "mine.txt", "mine");
    fs::create_directory(final_path);
    touch(final_path / "theirs.txt", "theirs");
    CHECK_THROWS_AS(staged.commit(), hcsl::IoError);
  }
  CHECK(hcsl::read_text_file(final_path / "theirs.txt") == "theirs");
  CHECK(!fs::exists(final_path / "mine.txt"));
  CHECK(dir.entries() == std::vector<std::string>{"run"});
}

// -- what an output may replace (issue 9, defects 4, 6, 8) --------------------------------------

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const hcsl::Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE(
    "atomic_file: a device node, a FIFO and a directory are never replaced by a file output") {
  TempDir dir;
  // /dev/null is a character device: no temporary is created beside it and it stays a device.
  if (fs::is_character_file("/dev/null")) {
    CHECK(error_of([] { hcsl::write_text_file("/dev/null", "{}"); }) ==
          "/dev/null: is not a regular file (a device, FIFO or socket); hcsl replaces only "
          "regular files with its outputs");
    CHECK(fs::is_character_file(fs::symlink_status("/dev/null")));
  }
  const fs::path fifo = dir.path / "pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(error_of([&] { hcsl::write_text_file(fifo, "x"); }).find("is not a regular file") !=
        std::string::npos);
  CHECK(fs::is_fifo(fs::symlink_status(fifo)));
  fs::create_directory(dir.path / "sub");
  CHECK(error_of([&] { hcsl::write_text_file(dir.path / "sub", "x"); }) ==
        (dir.path / "sub").string() +
            ": is a directory; a file output replaces only a regular file");
  CHECK(fs::is_empty(dir.path / "sub"));
  CHECK(dir.entries().size() == 2);  // no temporaries
  // A directory output onto a file or a FIFO.
  touch(dir.path / "file", "f");
  CHECK(error_of([&] {
          hcsl::StagedDirectory s(dir.path / "file", true);
        }).find(": is a file, not a directory hcsl wrote") != std::string::npos);
  CHECK(error_of([&] {
          hcsl::StagedDirectory s(fifo, true);
        }).find(": is not a regular file, not a directory hcsl wrote") != std::string::npos);
  CHECK(hcsl::read_text_file(dir.path / "file") == "f");
}

TEST_CASE("atomic_file: symbolic links are neither followed nor replaced") {
  TempDir dir;
  touch(dir.path / "target.txt", "target");
  fs::create_symlink("target.txt", dir.path / "link.txt");
  CHECK(error_of([&] { hcsl::write_text_file(dir.path / "link.txt", "new"); }) ==
        (dir.path / "link.txt").string() +
            ": is a symbolic link; hcsl neither follows nor replaces links with its outputs (give "
            "the real path or another name)");
  CHECK(fs::is_symlink(dir.path / "link.txt"));
  CHECK(hcsl::read_text_file(dir.path / "target.txt") == "target");
  // A dangling link too.
  fs::create_symlink("nowhere", dir.path / "dangling");
  CHECK(error_of([&] {
          hcsl::write_text_file(dir.path / "dangling", "x");
        }).find("is a symbolic link") != std::string::npos);
  CHECK(!fs::exists(dir.path / "nowhere"));
  // A directory output onto a link to an hcsl directory.
  {
    hcsl::StagedDirectory staged(dir.path / "real", false);
    staged.commit();
  }
  fs::create_directory_symlink("real", dir.path / "dirlink");
  CHECK(error_of([&] {
          hcsl::StagedDirectory s(dir.path / "dirlink", true);
        }).find("dirlink: is a symbolic link") != std::string::npos);
  CHECK(fs::is_symlink(dir.path / "dirlink"));
  CHECK(dir.entries().size() == 5);
}

TEST_CASE("atomic_file: inputs of the run are never replaced, outside a run they may be") {
  TempDir dir;
  const fs::path scene = dir.path / "S.json";
  touch(scene, "{}");
  fs::create_hard_link(scene, dir.path / "hard.json");
  {
    hcsl::RunInputs run;
    CHECK(hcsl::read_text_file(scene) == "{}");
    CHECK(error_of([&] { hcsl::write_text_file(scene, "replaced"); }) ==
          scene.string() +
              ": is an input of this run; hcsl never replaces its own inputs "
              "(choose another output)");
    // The same file under another name (a hard link) is the same input.
    CHECK(error_of([&] {
            hcsl::write_text_file(dir.path / "hard.json", "x");
          }).find("is an input of this run") != std::string::npos);
    // A directory output onto the input file, or onto the directory holding it.
    CHECK(error_of([&] { hcsl::StagedDirectory s(scene, true); }).find("is an input of this run") !=
          std::string::npos);
    touch(dir.path / hcsl::kOutputMarker, "hcsl output directory\n");
    CHECK(error_of([&] { hcsl::StagedDirectory s(dir.path, true); }) ==
          dir.path.string() + ": holds an input of this run (" + scene.string() +
              "); hcsl never replaces its own inputs (choose another output)");
    // Other files are fine.
    hcsl::write_text_file(dir.path / "other.json", "ok");
  }
  CHECK(hcsl::read_text_file(scene) == "{}");
  // Outside a run nothing is registered: a library caller may rewrite what it read.
  hcsl::write_text_file(scene, "rewritten");
  CHECK(hcsl::read_text_file(scene) == "rewritten");
}

TEST_CASE("atomic_file: --overwrite replaces only a directory with the hcsl marker") {
  TempDir dir;
  const fs::path out = dir.path / "out";
  {
    hcsl::StagedDirectory staged(out, false);
    touch(staged.staging() / "a.txt", "1");
    staged.commit();
  }
  CHECK(hcsl::read_text_file(out / hcsl::kOutputMarker).rfind("hcsl output directory\nhost: ", 0) ==
        0);
  {
    hcsl::StagedDirectory staged(out, true);
    touch(staged.staging() / "b.txt", "2");
    staged.commit();
  }
  CHECK(!fs::exists(out / "a.txt"));
  CHECK(hcsl::read_text_file(out / "b.txt") == "2");
  // Someone swaps in a foreign directory between the constructor and commit: refused then too.
  {
    hcsl::StagedDirectory staged(out, true);
    fs::remove(out / hcsl::kOutputMarker);
    CHECK(error_of([&] { staged.commit(); }).find("is not a directory hcsl wrote") !=
          std::string::npos);
  }
  CHECK(hcsl::read_text_file(out / "b.txt") == "2");
  CHECK(dir.entries() == std::vector<std::string>{"out"});
}

TEST_CASE("atomic_file: an empty output path is an error") {
  CHECK(error_of([] { hcsl::write_text_file("", "x"); }) ==
        "'': the output path is empty (expected a file name)");
  CHECK(error_of([] { hcsl::StagedDirectory s("", false); }) ==
        "'': the output path is empty (expected a directory name)");
}

TEST_CASE("atomic_file: a write error inside a staging directory names the final path") {
  TempDir dir;
  const fs::path out = dir.path / "capture";
  hcsl::StagedDirectory staged(out, false);
  fs::create_directory(staged.staging() / "frames");
  const std::string message = error_of([&] {
    hcsl::write_atomically(staged.staging() / "frames" / "f.exr", [&](const fs::path& tmp) {
      throw hcsl::IoError(
          (staged.staging() / "frames" / "f.exr").string(),
          "cannot write EXR: error writing " + tmp.string() + ": No space left on device");
    });
  });
  const std::string final_file = (out / "frames" / "f.exr").string();
  // The temporary's name, quoted by the writer, becomes the user's path too.
  CHECK(message == final_file + ": cannot write EXR: error writing " + final_file +
                       ": No space left on device");
  CHECK(message.find(staged.staging().filename().string()) == std::string::npos);
  CHECK(message.rfind(": No space left on device") != std::string::npos);
}

TEST_CASE("atomic_file: stale staging of a dead process is removed, a live one's is kept") {
  TempDir dir;
  // A child that exits at once: its pid is dead (and reaped) afterwards.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  REQUIRE(child > 0);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  const std::string dead = std::to_string(child);
  const std::string alive = std::to_string(::getppid());  // our parent: alive
  fs::create_directories(dir.path / (".run.tmp-" + dead + "-0") / "frames");
  touch(dir.path / (".run.tmp-" + dead + "-0") / "frames" / "x.exr", "partial");
  fs::create_directory(dir.path / (".old.tmp-" + alive + "-3"));
  touch(dir.path / (".file.json.tmp-" + dead + "-1"), "a temporary file: kept");
  fs::create_directory(dir.path / (".other.tmp-" + dead + "-2"));
  touch(dir.path / (".other.tmp-" + dead + "-2") / hcsl::kOutputMarker,
        "hcsl output directory\nhost: some-other-host\n");
  fs::create_directory(dir.path / ("run.tmp-" + dead + "-4"));  // not hidden: not ours
  CHECK(hcsl::remove_stale_staging(dir.path) == 1);
  auto names = dir.entries();
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{".file.json.tmp-" + dead + "-1",
                                          ".old.tmp-" + alive + "-3", ".other.tmp-" + dead + "-2",
                                          "run.tmp-" + dead + "-4"});
  // A StagedDirectory into the same parent does the same housekeeping.
  fs::create_directory(dir.path / (".run.tmp-" + dead + "-9"));
  { hcsl::StagedDirectory staged(dir.path / "run", false); }
  CHECK(!fs::exists(dir.path / (".run.tmp-" + dead + "-9")));
}
