#include "core/json_lines.hpp"

#include <cctype>
#include <cstring>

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

std::string child_key(int parent, std::string_view component) {
  std::string key(sizeof parent, '\0');
  std::memcpy(key.data(), &parent, sizeof parent);
  key.append(component);
  return key;
}

void append_utf8(std::string& out, unsigned code) {
  if (code < 0x80) {
    out += static_cast<char>(code);
  } else if (code < 0x800) {
    out += static_cast<char>(0xC0 | (code >> 6));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else if (code < 0x10000) {
    out += static_cast<char>(0xE0 | (code >> 12));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (code >> 18));
    out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  }
}

}  // namespace

int JsonLineIndex::child(int parent, std::string_view component) const {
  auto it = m_children.find(child_key(parent, component));
  return it == m_children.end() ? -1 : it->second;
}

int JsonLineIndex::find(int node, std::string_view path) const {
  if (path.empty()) return node;
  if (path[0] == '[') {
    const std::size_t close = path.find(']');
    if (close == std::string_view::npos) return -1;
    const int c = child(node, path.substr(0, close + 1));
    return c < 0 ? -1 : find(c, path.substr(close + 1));
  }
  if (path[0] != '.') return -1;
  // The key ends at some later '.' or '[' or at the end; keys may themselves hold '.' or '['.
  for (std::size_t end = 1; end <= path.size(); ++end) {
    if (end < path.size() && path[end] != '.' && path[end] != '[') continue;
    const int c = child(node, path.substr(0, end));
    if (c < 0) continue;
    const int found = find(c, path.substr(end));
    if (found >= 0) return found;
  }
  return -1;
}

int JsonLineIndex::line(std::string_view path) const {
  if (m_line.empty()) return 0;
  int node = -1;
  if (!path.empty() && path[0] == '[') node = find(0, path);
  if (node < 0) node = find(0, path.empty() ? path : std::string_view("." + std::string(path)));
  return node < 0 ? 0 : m_line[static_cast<std::size_t>(node)];
}

// One pass over the text with an explicit stack of open arrays/objects (no recursion).
class JsonLineScanner {
 public:
  explicit JsonLineScanner(const std::string& text) : m_text(text) {}

  JsonLineIndex run() {
    m_index.m_line.push_back(1);  // the root
    skip_space();
    if (!start_value(0, "")) return std::move(m_index);
    while (!m_stack.empty() && !m_stopped) step();
    return std::move(m_index);
  }

 private:
  struct Frame {
    int node;
    bool is_object;
    std::size_t next_index = 0;
    std::string component;  // how the parent reaches this node ('.' + key or '[' + index + ']')
  };

  const std::string& m_text;
  std::size_t m_pos = 0;
  int m_line = 1;
  bool m_stopped = false;
  std::vector<Frame> m_stack;
  JsonLineIndex m_index;

  bool done() const { return m_pos >= m_text.size(); }
  char peek() const { return done() ? '\0' : m_text[m_pos]; }
  char peek_next() const { return m_pos + 1 < m_text.size() ? m_text[m_pos + 1] : '\0'; }
  void advance() {
    if (m_text[m_pos] == '\n') ++m_line;
    ++m_pos;
  }

  void skip_space() {
    while (!done()) {
      const char c = peek();
      if (std::isspace(static_cast<unsigned char>(c))) {
        advance();
      } else if (c == '/' && peek_next() == '/') {
        while (!done() && peek() != '\n') advance();
      } else if (c == '/' && peek_next() == '*') {
        advance();
        advance();
        while (!done() && !(peek() == '*' && peek_next() == '/')) advance();
        if (!done()) {
          advance();
          advance();
        }
      } else {
        break;
      }
    }
  }

  unsigned hex4() {
    unsigned code = 0;
    for (int i = 0; i < 4; ++i) {
      if (done() || !std::isxdigit(static_cast<unsigned char>(peek()))) return 0xFFFD;
      const char c = peek();
      code = code * 16 + static_cast<unsigned>(std::isdigit(static_cast<unsigned char>(c))
                                                   ? c - '0'
                                                   : std::tolower(c) - 'a' + 10);
      advance();
    }
    return code;
  }

  // A string token, its escapes decoded as JSON does (so keys match nlohmann's).
  std::string string_token() {
    std::string out;
    advance();  // opening quote
    while (!done() && peek() != '"') {
      if (peek() != '\\') {
        out += peek();
        advance();
        continue;
      }
      advance();
      if (done()) break;
      const char e = peek();
      advance();
      switch (e) {
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned code = hex4();
          if (code >= 0xD800 && code < 0xDC00 && peek() == '\\' && peek_next() == 'u') {
            advance();
            advance();
            const unsigned low = hex4();
            if (low >= 0xDC00 && low < 0xE000)
              code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
          }
          append_utf8(out, code);
          break;
        }
        default:
          out += e;  // \" \\ \/
      }
    }
    if (!done()) advance();  // closing quote
    return out;
  }

  int add_node(int parent, const std::string& component, int line) {
    const int id = static_cast<int>(m_index.m_line.size());
    m_index.m_line.push_back(line);
    auto [it, inserted] = m_index.m_children.emplace(child_key(parent, component), id);
    if (!inserted) {
      if (m_index.duplicate_key_path.empty()) {
        std::string path;
        for (const Frame& f : m_stack) path += f.component;
        path += component;
        m_index.duplicate_key_path = path.size() > 0 && path[0] == '.' ? path.substr(1) : path;
        m_index.duplicate_line = line;
      }
      it->second = id;  // the parser keeps the last value
    }
    return id;
  }

  // Starts the value of `node` at the current position: opens a frame for an array/object,
  // consumes a scalar. False when the scan must stop (too deep, or nothing there).
  bool start_value(int node, std::string component) {
    if (done()) return false;
    const char c = peek();
    if (c == '{' || c == '[') {
      if (static_cast<int>(m_stack.size()) >= kMaxJsonNesting) {
        m_index.too_deep_line = m_line;
        m_stopped = true;
        return false;
      }
      advance();
      m_stack.push_back(Frame{node, c == '{', 0, std::move(component)});
      return true;
    }
    const std::size_t before = m_pos;
    if (c == '"') {
      string_token();
    } else {
      while (!done() && std::strchr(",]}", peek()) == nullptr &&
             !std::isspace(static_cast<unsigned char>(peek())) && peek() != '/')
        advance();
    }
    if (m_pos == before) {
      m_stopped = true;  // malformed: the parser reports it
      return false;
    }
    after_value();
    return true;
  }

  void after_value() {
    skip_space();
    if (peek() == ',') advance();
  }

  void close_frame() {
    advance();  // } or ]
    m_stack.pop_back();
    after_value();
  }

  void step() {
    skip_space();
    if (done()) {
      m_stopped = true;
      return;
    }
    Frame& frame = m_stack.back();
    if (frame.is_object) {
      if (peek() == '}') return close_frame();
      if (peek() != '"') {
        m_stopped = true;
        return;
      }
      const int key_line = m_line;
      std::string component = "." + string_token();
      const int node = add_node(frame.node, component, key_line);
      skip_space();
      if (peek() != ':') {
        m_stopped = true;
        return;
      }
      advance();
      skip_space();
      start_value(node, std::move(component));  // may invalidate `frame`
    } else {
      if (peek() == ']') return close_frame();
      std::string component = "[" + std::to_string(frame.next_index++) + "]";
      const int node = add_node(frame.node, component, m_line);
      start_value(node, std::move(component));
    }
  }
};

JsonLineIndex index_json_lines(const std::string& text) {
  JsonLineScanner scanner(text);
  return scanner.run();
}

}  // namespace hcsl
