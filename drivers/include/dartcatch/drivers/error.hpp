#pragma once
// Errors are values. Off the hot path (files, configuration) an Error carries a message that
// names what failed and where ("recording/cam0/frames.csv:17: bad number 'x' in column t_ns").
#include <expected>
#include <string>
#include <utility>

namespace dartcatch {

struct Error {
  std::string message;
};

template <class T>
using Result = std::expected<T, Error>;

inline std::unexpected<Error> fail(std::string message) {
  return std::unexpected<Error>(Error{std::move(message)});
}

}  // namespace dartcatch
