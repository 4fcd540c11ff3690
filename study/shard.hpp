// One shard of a job split over processes or machines: "K/N" (1 <= K <= N) holds item i exactly
// when i mod N == K - 1, so N shards hold every item once whatever the order they run in.
// Used by `hcsl study`, `hcsl dataset vehicles` and `hcsl classify sweep` (--shard K/N).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace hcsl::study {

struct Shard {
  int index = 1;  // K, 1-based
  int count = 1;  // N
  bool holds(std::size_t item) const {
    return item % static_cast<std::size_t>(count) == static_cast<std::size_t>(index - 1);
  }
  bool whole() const { return count == 1; }
};

// "K/N" -> Shard. Throws ValueError naming the text for anything else: not two integers,
// N < 1, K < 1 or K > N ("0/0", "3/2").
Shard parse_shard(std::string_view text);
std::string to_string(const Shard& shard);

}  // namespace hcsl::study
