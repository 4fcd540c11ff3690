#include "tools/cli_options.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace hcsl::tools {

namespace {

constexpr std::size_t kEchoMaxChars = 40;

// The value as typed, cut when long.
std::string cut(const std::string& value) {
  if (value.size() <= kEchoMaxChars) return value;
  return value.substr(0, kEchoMaxChars) + "... (" + std::to_string(value.size()) + " characters)";
}

// The value as typed, for a message: quoted when empty or holding blanks, cut when long.
std::string echo(const std::string& value) {
  std::string v = cut(value);
  if (v.empty() || v.find_first_of(" \t\n\r") != std::string::npos) v = "'" + v + "'";
  return v;
}

std::string expected(const std::string& text, const std::string& value,
                     const std::string& note = "") {
  return "expected " + text + ", got " + echo(value) + note;
}

std::string number_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

struct ParsedInteger {
  bool ok = false;         // decimal digits with an optional sign
  bool too_large = false;  // the magnitude exceeds 2^64 - 1
  bool negative = false;
  std::uint64_t magnitude = 0;
};

ParsedInteger parse_integer(const std::string& s) {
  ParsedInteger p;
  std::size_t i = 0;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    p.negative = s[0] == '-';
    i = 1;
  }
  if (i == s.size()) return p;
  for (std::size_t k = i; k < s.size(); ++k)
    if (s[k] < '0' || s[k] > '9') return p;
  p.ok = true;
  const auto r = std::from_chars(s.data() + i, s.data() + s.size(), p.magnitude);
  p.too_large = r.ec == std::errc::result_out_of_range;
  if (p.magnitude == 0) p.negative = false;
  return p;
}

// v >= min for v = (negative ? -magnitude : magnitude).
bool at_least(const ParsedInteger& p, std::int64_t min) {
  if (p.too_large) return !p.negative;
  if (!p.negative) return min <= 0 || p.magnitude >= static_cast<std::uint64_t>(min);
  if (min >= 0) return false;
  const std::uint64_t limit = static_cast<std::uint64_t>(-(min + 1)) + 1;  // |min|
  return p.magnitude <= limit;
}

}  // namespace

UsageError::UsageError(const std::string& option, const std::string& message)
    : CLI::ParseError("UsageError", option + ": " + message, kExitUsageError) {}

UsageError::UsageError(const std::string& message)
    : CLI::ParseError("UsageError", message, kExitUsageError) {}

Range integer_range(std::int64_t min, std::uint64_t max, bool state_max) {
  Range r;
  r.text = state_max ? "an integer from " + std::to_string(min) + " to " + std::to_string(max)
                     : "an integer >= " + std::to_string(min);
  r.test = [min, max, state_max, text = r.text](std::string& value) -> std::string {
    const ParsedInteger p = parse_integer(value);
    if (!p.ok || !at_least(p, min)) return expected(text, value);
    if (p.too_large || (!p.negative && p.magnitude > max))
      return expected(text, value, state_max ? "" : " (at most " + std::to_string(max) + ")");
    // CLI11 converts with strtoll base 0 ("010" would be octal): hand it plain decimal.
    value = (p.negative ? "-" : "") + std::to_string(p.magnitude);
    return "";
  };
  return r;
}

Range power_of_two_in(std::int64_t min, std::int64_t max) {
  Range r;
  r.text = "a power of two from " + std::to_string(min) + " to " + std::to_string(max);
  const Range inner = integer_in(min, max);
  r.test = [inner, text = r.text](std::string& value) -> std::string {
    const std::string typed = value;
    if (!inner.test(value).empty()) return expected(text, typed);
    const std::uint64_t v = std::stoull(value);
    if ((v & (v - 1)) != 0) return expected(text, typed);
    return "";
  };
  return r;
}

Range number_in(const Interval& iv) {
  Range r;
  const bool has_min = std::isfinite(iv.min), has_max = std::isfinite(iv.max);
  if (has_min && has_max) {
    r.text = std::string("a number in ") + (iv.min_open ? "(" : "[") + number_text(iv.min) + ", " +
             number_text(iv.max) + (iv.max_open ? ")" : "]");
  } else if (has_min) {
    r.text = "a finite number " + std::string(iv.min_open ? "> " : ">= ") + number_text(iv.min);
  } else if (has_max) {
    r.text = "a finite number " + std::string(iv.max_open ? "< " : "<= ") + number_text(iv.max);
  } else {
    r.text = "a finite number";
  }
  r.test = [iv, text = r.text](std::string& value) -> std::string {
    const char* first = value.data();
    const char* last = value.data() + value.size();
    if (first != last && *first == '+') ++first;
    double v = 0.0;
    const auto res = std::from_chars(first, last, v, std::chars_format::general);
    if (res.ec != std::errc() || res.ptr != last || !std::isfinite(v)) return expected(text, value);
    const bool below = iv.min_open ? !(v > iv.min) : !(v >= iv.min);
    const bool above = iv.max_open ? !(v < iv.max) : !(v <= iv.max);
    if (below || above) return expected(text, value);
    return "";
  };
  return r;
}

Range or_word(const Range& range, const std::string& word) {
  Range r;
  r.text = range.text + " or " + word;
  r.test = [range, word, text = r.text](std::string& value) -> std::string {
    if (value == word) return "";
    const std::string typed = value;
    return range.test(value).empty() ? "" : expected(text, typed);
  };
  return r;
}

Range one_of(const std::vector<std::string>& choices) {
  Range r;
  r.text = "one of ";
  for (std::size_t i = 0; i < choices.size(); ++i) r.text += (i ? ", " : "") + choices[i];
  r.test = [choices, text = r.text](std::string& value) -> std::string {
    for (const auto& c : choices)
      if (value == c) return "";
    return expected(text, value);
  };
  return r;
}

CLI::Option* with_range(CLI::Option* option, const Range& range) {
  auto test = range.test;
  // transform, not check: a check may not rewrite the value (integers go on as plain decimal).
  option->transform(CLI::Validator([test](std::string& value) { return test(value); }, ""));
  option->description(option->get_description() + " [" + range.text + "]");
  return option;
}

namespace {

// The subcommands the arguments selected, "hcsl classify train".
CLI::App* deepest_parsed(CLI::App& app, std::string& path) {
  CLI::App* current = &app;
  path = "hcsl";
  for (;;) {
    auto subs = current->get_subcommands();
    if (subs.empty()) return current;
    current = subs.front();
    path += " " + current->get_name();
  }
}

// CLI11 answers a mistyped subcommand with "A subcommand is required"; name the word instead:
// walk the arguments down the subcommand tree (skipping options and their values) and report
// the first word that is not a subcommand where one is required. Empty if there is none.
std::string unknown_subcommand(CLI::App& app, int argc, char** argv) {
  CLI::App* current = &app;
  std::string where = "hcsl";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.size() > 1 && word[0] == '-') {
      const std::string name = word.substr(0, word.find('='));
      const CLI::Option* opt = current->get_option_no_throw(name);
      if (opt && word.find('=') == std::string::npos && opt->get_items_expected_min() > 0) ++i;
      continue;
    }
    CLI::App* sub = nullptr;
    for (CLI::App* s : current->get_subcommands([](CLI::App*) { return true; }))
      if (s->get_name() == word) sub = s;
    if (sub) {
      current = sub;
      where += " " + sub->get_name();
      continue;
    }
    auto subs = current->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) return "";
    std::string names;
    for (CLI::App* s : subs) names += (names.empty() ? "" : ", ") + s->get_name();
    return "unknown command '" + cut(word) + "' for '" + where + "' (expected one of: " + names +
           ")";
  }
  // No word where a command is required: name the choices at the deepest level reached.
  auto subs = current->get_subcommands([](CLI::App*) { return true; });
  std::string names;
  for (CLI::App* s : subs) names += (names.empty() ? "" : ", ") + s->get_name();
  return "'" + where + "' needs a command (one of: " + names + "); see '" + where + " --help'";
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string usage_error_line(const CLI::ParseError& error, CLI::App& app, int argc, char** argv) {
  std::string path;
  deepest_parsed(app, path);
  const std::string help = " (see '" + path + " --help')";
  const std::string what = error.what();
  if (dynamic_cast<const CLI::ExtrasError*>(&error)) {
    const auto left = app.remaining(true);
    if (!left.empty()) {
      const std::string word = left.front();
      if (word.size() > 1 && word[0] == '-')
        return word.substr(0, word.find('=')) + ": unknown option for '" + path + "'" + help;
      return "unexpected argument '" + cut(word) + "' for '" + path + "'" + help;
    }
    return what;
  }
  if (dynamic_cast<const CLI::RequiredError*>(&error)) {
    if (what.rfind("A subcommand", 0) == 0 || what.rfind("Requires at least", 0) == 0) {
      const auto left = app.remaining(true);  // "hcsl --no-such": the option is the problem
      if (!left.empty() && left.front().size() > 1 && left.front()[0] == '-')
        return left.front().substr(0, left.front().find('=')) + ": unknown option for '" + path +
               "'" + help;
      return unknown_subcommand(app, argc, argv);
    }
    if (ends_with(what, " is required"))
      return what.substr(0, what.size() - 12) + ": required" + help;
    return what;
  }
  if (dynamic_cast<const CLI::ExcludesError*>(&error)) {
    const auto at = what.find(" excludes ");
    if (at != std::string::npos)
      return what.substr(0, at) + ": cannot be combined with " + what.substr(at + 10);
    return what;
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&error)) {
    // "Expected exactly 2 arguments to --band, got 1" -> "--band: expected 2 values, got 1".
    const std::string lead = "Expected exactly ";
    const auto to = what.find(" arguments to ");
    const auto got = what.rfind(", got ");
    if (what.rfind(lead, 0) == 0 && to != std::string::npos && got != std::string::npos &&
        got > to) {
      const std::string count = what.substr(lead.size(), to - lead.size());
      const std::string name = what.substr(to + 14, got - to - 14);
      return name + ": expected " + count + " values, got " + what.substr(got + 6);
    }
    // "--band: At least 2 required but received 1" -> "--band: expected 2 values, got 1".
    const std::string received = " required but received ";
    for (const std::string bound : {": At least ", ": At Most "}) {
      const auto l = what.find(bound), r = what.find(received);
      if (l != std::string::npos && r != std::string::npos && r > l)
        return what.substr(0, l) + ": expected " +
               (bound == ": At Most " ? std::string("at most ") : std::string()) +
               what.substr(l + bound.size(), r - l - bound.size()) + " values, got " +
               what.substr(r + received.size());
    }
    return what;
  }
  if (dynamic_cast<const CLI::ConversionError*>(&error)) {
    // "The value X is not an allowed value for NAME" / "Could not convert: NAME = X".
    const std::string lead = "The value ", mid = " is not an allowed value for ";
    const auto at = what.find(mid);
    if (what.rfind(lead, 0) == 0 && at != std::string::npos)
      return what.substr(at + mid.size()) + ": cannot read " +
             echo(what.substr(lead.size(), at - lead.size()));
    const std::string conv = "Could not convert: ";
    const auto eq = what.find(" = ");
    if (what.rfind(conv, 0) == 0 && eq != std::string::npos)
      return what.substr(conv.size(), eq - conv.size()) + ": cannot read " +
             echo(what.substr(eq + 3));
    return what;
  }
  return what;  // ValidationError ("--opt: expected ..."), UsageError, others
}

}  // namespace hcsl::tools
