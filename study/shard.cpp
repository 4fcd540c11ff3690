#include "study/shard.hpp"

#include <charconv>

#include "core/errors.hpp"

namespace hcsl::study {

Shard parse_shard(std::string_view text) {
  auto fail = [&](const std::string& why) {
    throw ValueError("--shard '" + std::string(text) + "': " + why +
                     " (expected K/N with 1 <= K <= N, e.g. 2/3)");
  };
  const auto slash = text.find('/');
  if (slash == std::string_view::npos) fail("no '/'");
  auto integer = [&](std::string_view s, int& out) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size())
      fail(std::string(1, '\'').append(s).append("' is not an integer"));
  };
  Shard shard;
  integer(text.substr(0, slash), shard.index);
  integer(text.substr(slash + 1), shard.count);
  if (shard.count < 1) fail("N must be at least 1");
  if (shard.index < 1 || shard.index > shard.count) fail("K must be between 1 and N");
  return shard;
}

std::string to_string(const Shard& shard) {
  return std::to_string(shard.index) + "/" + std::to_string(shard.count);
}

}  // namespace hcsl::study
