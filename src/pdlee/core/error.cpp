#include "pdlee/core/error.hpp"

#include <fmt/format.h>

namespace pdlee {

std::string SourceLocation::str() const {
  if (!origin.empty()) return file.empty() ? origin : fmt::format("{} ({})", file, origin);
  if (line <= 0) return file;
  return fmt::format("{}:{}:{}", file, line, column);
}

static std::string compose(const SourceLocation& loc, const std::string& key, const std::string& message) {
  if (key.empty()) return fmt::format("{}: error: {}", loc.str(), message);
  return fmt::format("{}: error: key '{}': {}", loc.str(), key, message);
}

InputError::InputError(SourceLocation loc, std::string key, const std::string& message)
    : std::runtime_error(compose(loc, key, message)), loc_(std::move(loc)), key_(std::move(key)), message_(message) {}

}  // namespace pdlee
