#include "proto/convert/json_locator.h"

#include <cctype>

#include "core/common/format.h"

namespace conelab {
namespace {

class Scanner {
 public:
  // With a `target` path, remembers the line of the longest prefix of it that is a value.
  explicit Scanner(std::string_view text) : s_(text) {}
  Scanner(std::string_view text, std::string_view target)
      : s_(text), target_(target), has_target_(true) {}

  std::string Run() {
    SkipSpace();
    if (!Value()) return error_;
    SkipSpace();
    if (i_ != s_.size()) return Error("unexpected text after the JSON value");
    return "";
  }

  std::optional<int> target_line() const { return target_line_; }

 private:
  // The current value's path is path_; each nested value appends its component and removes it
  // when it returns.
  bool Value() {
    SkipSpace();
    NoteIfOnTarget();
    if (i_ >= s_.size()) return Fail("unexpected end of text");
    const char c = s_[i_];
    if (c == '{' || c == '[') {
      if (depth_ == kMaxJsonDepth) {
        return Fail("nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels");
      }
      ++depth_;
      const bool ok = c == '{' ? Object() : Array();
      --depth_;
      return ok;
    }
    if (c == '"') return String(nullptr);
    if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) return Number();
    for (const std::string_view word : {"true", "false", "null"}) {
      if (s_.substr(i_, word.size()) == word) {
        Advance(word.size());
        return true;
      }
    }
    return Fail(std::string("unexpected character '") + c + "'");
  }

  void NoteIfOnTarget() {
    if (!has_target_ || path_.size() > target_.size() || path_.size() < target_length_) return;
    if (target_.compare(0, path_.size(), path_) != 0) return;
    const bool whole_component = path_.empty() || path_.size() == target_.size() ||
                                 target_[path_.size()] == '.' || target_[path_.size()] == '[';
    if (!whole_component) return;
    target_length_ = path_.size();
    target_line_ = line_;
  }

  // Appends a path component for the nested value that follows and removes it afterwards.
  bool Nested(std::string_view component, bool dotted) {
    const size_t mark = path_.size();
    if (dotted && !path_.empty()) path_ += '.';
    path_ += component;
    const bool ok = Value();
    path_.resize(mark);
    return ok;
  }

  bool Object() {
    Advance(1);
    SkipSpace();
    if (Peek('}')) return Advance(1), true;
    while (true) {
      SkipSpace();
      std::string key;
      if (!Peek('"')) return Fail("expected a \"key\"");
      if (!String(&key)) return false;
      SkipSpace();
      if (!Peek(':')) return Fail("expected ':' after the key " + QuoteForMessage(key));
      Advance(1);
      if (!Nested(key, /*dotted=*/true)) return false;
      SkipSpace();
      if (Peek(',')) {
        Advance(1);
        continue;
      }
      if (Peek('}')) return Advance(1), true;
      return Fail("expected ',' or '}' after the value of " + QuoteForMessage(key));
    }
  }

  bool Array() {
    Advance(1);
    SkipSpace();
    if (Peek(']')) return Advance(1), true;
    for (int index = 0;; ++index) {
      if (!Nested("[" + std::to_string(index) + "]", /*dotted=*/false)) return false;
      SkipSpace();
      if (Peek(',')) {
        Advance(1);
        continue;
      }
      if (Peek(']')) return Advance(1), true;
      return Fail("expected ',' or ']' in the array");
    }
  }

  bool String(std::string* out) {
    Advance(1);
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\n') return Fail("unterminated string");
      if (s_[i_] == '\\') Advance(1);
      if (out != nullptr && i_ < s_.size()) out->push_back(s_[i_]);
      Advance(1);
    }
    if (i_ >= s_.size()) return Fail("unterminated string");
    Advance(1);
    return true;
  }

  bool Number() {
    const size_t start = i_;
    if (Peek('-')) Advance(1);
    while (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.' ||
                              s_[i_] == 'e' || s_[i_] == 'E' || s_[i_] == '+' || s_[i_] == '-')) {
      Advance(1);
    }
    if (i_ == start || (i_ == start + 1 && s_[start] == '-')) return Fail("malformed number");
    return true;
  }

  void SkipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) Advance(1);
  }
  bool Peek(char c) const { return i_ < s_.size() && s_[i_] == c; }
  void Advance(size_t n) {
    for (size_t k = 0; k < n && i_ < s_.size(); ++k, ++i_) {
      if (s_[i_] == '\n') {
        ++line_;
        column_ = 1;
      } else {
        ++column_;
      }
    }
  }
  bool Fail(const std::string& what) {
    error_ = Error(what);
    return false;
  }
  std::string Error(const std::string& what) const {
    return "line " + std::to_string(line_) + ", column " + std::to_string(column_) + ": " + what;
  }

  std::string_view s_;
  std::string_view target_;
  bool has_target_ = false;
  std::string path_;
  size_t target_length_ = 0;
  std::optional<int> target_line_;
  size_t i_ = 0;
  int line_ = 1, column_ = 1, depth_ = 0;
  std::string error_;
};

}  // namespace

JsonLocator::JsonLocator(std::string_view text) : text_(text) {
  syntax_error_ = Scanner(text).Run();
}

std::optional<int> JsonLocator::LineOf(std::string_view path) const {
  if (!syntax_error_.empty()) return std::nullopt;
  Scanner scanner(text_, path);
  (void)scanner.Run();
  return scanner.target_line();
}

}  // namespace conelab
