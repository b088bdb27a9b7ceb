#include "engine/io/toml_depth.hpp"

#include <cstddef>
#include <vector>

#include "engine/io/input_error.hpp"

namespace skelarm::io {
namespace {

/// One pass over the text that follows only what decides the nesting depth: [headers], dotted
/// keys, arrays and inline tables, with strings and comments skipped. No recursion: open
/// containers are a stack, which the depth limit keeps short.
class DepthScan {
 public:
  DepthScan(std::string_view text, const std::string& source_name, int max_depth)
      : text_(text), source_name_(source_name), max_depth_(max_depth) {}

  void run() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        advance();
        if (open_.empty()) expect_key_ = true;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        advance();
      } else if (c == '#') {
        skip_comment();
      } else if (expect_key_) {
        key_or_header(c);
      } else {
        value_char(c);
      }
    }
  }

 private:
  /// A container open in the text (an array '[' or an inline table '{'), with the depth of
  /// its contents.
  struct Open {
    char kind;
    int depth;
  };

  void key_or_header(char c) {
    if (open_.empty() && c == '[') {
      header();
    } else if (c == '}' && in_inline_table()) {
      close();
    } else {
      key();
    }
  }

  void value_char(char c) {
    if (c == '"' || c == '\'') {
      skip_string();
    } else if (c == '[' || c == '{') {
      open(c);
    } else if (c == ']' || c == '}') {
      close();
    } else {
      if (c == ',' && in_inline_table()) expect_key_ = true;
      advance();
    }
  }

  /// [a.b.c] or [[a.b.c]]: the tables of the header, and for [[…]] the array and its element.
  void header() {
    const int line = line_, column = column_;
    advance();
    const bool array = pos_ < text_.size() && text_[pos_] == '[';
    if (array) advance();
    int segments = 1;
    while (pos_ < text_.size() && text_[pos_] != '\n') {
      const char c = text_[pos_];
      if (c == ']') {
        advance();
        if (array && pos_ < text_.size() && text_[pos_] == ']') advance();
        break;
      }
      if (c == '"' || c == '\'') {
        skip_string();
        continue;
      }
      if (c == '.') ++segments;
      advance();
    }
    table_depth_ = segments + (array ? 1 : 0);
    if (table_depth_ > max_depth_) too_deep(line, column);
    key_extra_ = 0;
    expect_key_ = false;
  }

  /// a.b.c = …: the tables a and a.b that the dotted key opens, up to its '='.
  void key() {
    const int line = line_, column = column_;
    int segments = 1;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '=') {
        advance();
        break;
      }
      if (c == '\n' || c == ',' || c == '}') break;
      if (c == '"' || c == '\'') {
        skip_string();
        continue;
      }
      if (c == '.') {
        ++segments;
        if (context_depth() + segments - 1 > max_depth_) too_deep(line, column);
      }
      advance();
    }
    key_extra_ = segments - 1;
    expect_key_ = false;
  }

  void open(char kind) {
    const int depth = context_depth() + key_extra_ + 1;
    if (depth > max_depth_) too_deep(line_, column_);
    open_.push_back({.kind = kind, .depth = depth});
    key_extra_ = 0;
    expect_key_ = kind == '{';
    advance();
  }

  void close() {
    advance();
    if (!open_.empty()) open_.pop_back();
    key_extra_ = 0;
    expect_key_ = false;
  }

  /// A basic or literal string, single- or multi-line, from its opening quote to past its end.
  void skip_string() {
    const char quote = text_[pos_];
    if (run_of(quote) >= 3) {
      for (int k = 0; k < 3; ++k)
        advance();
      while (pos_ < text_.size()) {
        if (text_[pos_] == quote && run_of(quote) >= 3) {
          const std::size_t run = run_of(quote) > 5 ? 5 : run_of(quote);
          for (std::size_t k = 0; k < run; ++k)
            advance();
          return;
        }
        skip_string_char(quote);
      }
      return;
    }
    advance();
    while (pos_ < text_.size() && text_[pos_] != '\n') {
      if (text_[pos_] == quote) {
        advance();
        return;
      }
      skip_string_char(quote);
    }
  }

  /// One character inside a string; an escape in a basic string takes the next one with it.
  void skip_string_char(char quote) {
    const bool escape = quote == '"' && text_[pos_] == '\\';
    advance();
    if (escape && pos_ < text_.size()) advance();
  }

  void skip_comment() {
    while (pos_ < text_.size() && text_[pos_] != '\n')
      advance();
  }

  /// The depth of the values written where the scan is: in the innermost open container, or
  /// under the last [header].
  int context_depth() const { return open_.empty() ? table_depth_ : open_.back().depth; }
  bool in_inline_table() const { return !open_.empty() && open_.back().kind == '{'; }

  std::size_t run_of(char c) const {
    std::size_t n = 0;
    while (pos_ + n < text_.size() && text_[pos_ + n] == c)
      ++n;
    return n;
  }

  /// Past one byte; columns count code points (UTF-8 continuation bytes add none).
  void advance() {
    const auto byte = static_cast<unsigned char>(text_[pos_++]);
    if (byte == '\n') {
      ++line_;
      column_ = 1;
    } else if ((byte & 0xC0) != 0x80) {
      ++column_;
    }
  }

  [[noreturn]] void too_deep(int line, int column) const {
    const std::string limit = std::to_string(max_depth_);
    throw InputError(source_name_, line, column, "",
                     "tables and arrays nested more than " + limit +
                         " levels deep; skelarm reads at most " + limit + " levels");
  }

  std::string_view text_;
  const std::string& source_name_;
  int max_depth_;
  std::size_t pos_{0};
  int line_{1};
  int column_{1};
  std::vector<Open> open_;
  int table_depth_{0};  // of the contents of the last [header]
  int key_extra_{0};    // tables opened by the dotted key before the value being read
  bool expect_key_{true};
};

}  // namespace

void check_toml_depth(std::string_view text, const std::string& source_name, int max_depth) {
  DepthScan(text, source_name, max_depth).run();
}

}  // namespace skelarm::io
