// Usage errors of the hcsl command line: the checks every numeric and choice option gets, and
// the one form every usage error takes.
//
//   hcsl: error: --threads: expected an integer >= 1, got 0
//
// Exit status: 0 success, 1 runtime error (a bad or unreadable input file, a failed write, a
// value that only the data can rule out), 2 usage error (an unknown option or command, a missing
// or malformed option value, a value outside the range its help text states).
//
// A check parses the text exactly as typed (no leading or trailing junk, decimal only; numbers
// must be finite: "nan", "inf" and overflowing "1e999" are refused) and, when it fails, CLI11
// prefixes its message with the option's long name. The value is echoed as typed (cut to 40
// characters), never reformatted, so a range never prints a 309-digit number. `with_range`
// also appends the accepted range to the option's help text, so help and check cannot drift.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace hcsl::tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntimeError = 1;
inline constexpr int kExitUsageError = 2;

// A usage error found after CLI11 has parsed (a combination of options, a list's syntax): caught
// and printed like CLI11's own. what() reads "OPTION: MESSAGE".
class UsageError : public CLI::ParseError {
 public:
  UsageError(const std::string& option, const std::string& message);
  explicit UsageError(const std::string& message);  // not tied to one option
};

// An accepted range: `text` for the help and the message ("an integer >= 1"), `test` returns ""
// for an accepted value (which it may rewrite in canonical form: integers as plain decimal),
// else "expected TEXT, got VALUE".
struct Range {
  std::string text;
  std::function<std::string(std::string&)> test;
};

// Integers in [min, max] (decimal digits, an optional sign).
Range integer_range(std::int64_t min, std::uint64_t max, bool state_max);
// An integer >= min that fits T (the largest T is only stated when a value exceeds it).
template <class T>
Range integer_at_least(std::int64_t min) {
  return integer_range(min, static_cast<std::uint64_t>(std::numeric_limits<T>::max()), false);
}
// An integer in [min, max].
inline Range integer_in(std::int64_t min, std::int64_t max) {
  return integer_range(min, static_cast<std::uint64_t>(max), true);
}
// A power of two in [min, max].
Range power_of_two_in(std::int64_t min, std::int64_t max);

// Finite real numbers in an interval; an infinite end is left unstated ("a finite number > 0").
struct Interval {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
};
Range number_in(const Interval& interval);
inline Range finite_number() {
  return number_in({});
}
inline Range number_at_least(double min) {
  return number_in({min, Interval{}.max, false, false});
}
inline Range number_above(double min) {
  return number_in({min, Interval{}.max, true, false});
}
inline Range number_between(double min, double max) {
  return number_in({min, max, false, false});
}

// The range, or the word itself ("a finite number >= 0 or auto").
Range or_word(const Range& range, const std::string& word);

// One of the given words ("expected one of l1, ls, nnls, got l2").
Range one_of(const std::vector<std::string>& choices);

// Adds the check to `option` (each value of a list option is checked) and appends
// " [RANGE]" to its help text. Returns `option` for chaining.
CLI::Option* with_range(CLI::Option* option, const Range& range);

// The one line (without "hcsl: error: ") for a CLI11 parse error of `app`; `argv` serves to name
// a mistyped (sub)command. Also used for UsageError.
std::string usage_error_line(const CLI::ParseError& error, CLI::App& app, int argc, char** argv);

}  // namespace hcsl::tools
