#pragma once
// Errors that carry where in the input they come from, so users see file:line:col and key.
#include <stdexcept>
#include <string>

namespace pdlee {

// Exit codes (design.md): 0 ok, 2 bad input, 3 numerical failure, 4 I/O failure, 130 interrupted.
enum ExitCode : int {
  kExitOk = 0,
  kExitInput = 2,
  kExitNumerical = 3,
  kExitIo = 4,
  kExitInterrupted = 130,
  kExitTerminated = 143
};

struct SourceLocation {
  SourceLocation() = default;
  SourceLocation(std::string f, int l = 0, int c = 0, std::string o = "")
      : file(std::move(f)), line(l), column(c), origin(std::move(o)) {}
  std::string file;
  int line = 0;        // 1-based; 0 when unknown (e.g. a --set override)
  int column = 0;      // 1-based
  std::string origin;  // "" for the file itself, or e.g. "--set"
  [[nodiscard]] std::string str() const;
};

// "1 element", "3 elements": a count and its noun for messages (a plain "s" plural is enough for
// the nouns the messages use).
inline std::string counted(long long n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

class InputError : public std::runtime_error {
 public:
  InputError(SourceLocation loc, std::string key, const std::string& message);
  [[nodiscard]] const SourceLocation& where() const { return loc_; }
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] const std::string& message() const { return message_; }  // without the place and key

 private:
  SourceLocation loc_;
  std::string key_, message_;
};

class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace pdlee
