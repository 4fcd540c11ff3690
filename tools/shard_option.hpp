// The --shard K/N option of hcsl study, dataset vehicles and classify sweep (study/shard.hpp):
// a value that is not K/N with 1 <= K <= N ("0/0", "3/2") is a usage error (exit status 2).
#pragma once

#include <string>

#include "core/errors.hpp"
#include "study/shard.hpp"
#include "tools/cli_options.hpp"

namespace hcsl::tools {

inline Range shard_range() {
  return {"K/N with 1 <= K <= N", [](std::string& value) -> std::string {
            try {
              (void)study::parse_shard(value);
              return "";
            } catch (const ValueError&) {
              return "expected K/N with 1 <= K <= N, got " + value;
            }
          }};
}

}  // namespace hcsl::tools
