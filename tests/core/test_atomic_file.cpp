#include <doctest/doctest.h>
#include <unistd.h>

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
