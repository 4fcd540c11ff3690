#include "core/json_lines.hpp"

#include <cctype>
#include <set>
#include <vector>

namespace hcsl {

std::string append_key(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string append_index(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

int line_of_offset(const std::string& text, std::size_t offset) {
  int line = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i)
    if (text[i] == '\n') ++line;
  return line;
}

namespace {

class Scanner {
 public:
  explicit Scanner(const std::string& text) : m_text(text) {}

  JsonLineIndex run() {
    skip_space();
    value("");
    return std::move(m_index);
  }

 private:
  const std::string& m_text;
  std::size_t m_pos = 0;
  int m_line = 1;
  JsonLineIndex m_index;

  bool done() const { return m_pos >= m_text.size(); }
  char peek() const { return done() ? '\0' : m_text[m_pos]; }
  void advance() {
    if (m_text[m_pos] == '\n') ++m_line;
    ++m_pos;
  }

  void skip_space() {
    while (!done()) {
      char c = peek();
      if (std::isspace(static_cast<unsigned char>(c))) {
        advance();
      } else if (c == '/' && m_pos + 1 < m_text.size() && m_text[m_pos + 1] == '/') {
        while (!done() && peek() != '\n') advance();
      } else if (c == '/' && m_pos + 1 < m_text.size() && m_text[m_pos + 1] == '*') {
        advance();
        advance();
        while (!done() && !(peek() == '*' && m_pos + 1 < m_text.size() && m_text[m_pos + 1] == '/'))
          advance();
        if (!done()) {
          advance();
          advance();
        }
      } else {
        break;
      }
    }
  }

  std::string string_token() {
    std::string out;
    advance();  // opening quote
    while (!done() && peek() != '"') {
      if (peek() == '\\') {
        advance();
        if (done()) break;
      }
      out += peek();
      advance();
    }
    if (!done()) advance();  // closing quote
    return out;
  }

  void value(const std::string& path) {
    if (done()) return;
    char c = peek();
    if (c == '{') {
      object(path);
    } else if (c == '[') {
      array(path);
    } else if (c == '"') {
      string_token();
    } else {
      while (!done() && std::string(",]}").find(peek()) == std::string::npos &&
             !std::isspace(static_cast<unsigned char>(peek())) && peek() != '/')
        advance();
    }
  }

  void object(const std::string& path) {
    advance();  // {
    std::set<std::string> seen;
    for (;;) {
      skip_space();
      if (done() || peek() == '}') break;
      if (peek() != '"') return;  // malformed: the parser reports it
      int key_line = m_line;
      std::string key = string_token();
      std::string child = append_key(path, key);
      if (!seen.insert(key).second && m_index.duplicate_key_path.empty()) {
        m_index.duplicate_key_path = child;
        m_index.duplicate_line = key_line;
      }
      m_index.line_of[child] = key_line;
      skip_space();
      if (peek() != ':') return;
      advance();
      skip_space();
      value(child);
      skip_space();
      if (peek() == ',') advance();
    }
    if (!done()) advance();  // }
  }

  void array(const std::string& path) {
    advance();  // [
    for (std::size_t i = 0;; ++i) {
      skip_space();
      if (done() || peek() == ']') break;
      std::string child = append_index(path, i);
      m_index.line_of[child] = m_line;
      std::size_t before = m_pos;
      value(child);
      if (m_pos == before) return;  // malformed
      skip_space();
      if (peek() == ',') advance();
    }
    if (!done()) advance();  // ]
  }
};

}  // namespace

JsonLineIndex index_json_lines(const std::string& text) {
  Scanner scanner(text);
  JsonLineIndex index = scanner.run();
  index.line_of.emplace("", 1);
  return index;
}

}  // namespace hcsl
