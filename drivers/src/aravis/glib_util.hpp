#pragma once
// Small glue between GLib's error and reference conventions and the project's Result values.
#include <arv.h>

#include <string>

namespace dartcatch::aravis::detail {

// Takes the message out of *error (and clears it); "" when there was none.
inline std::string take_message(GError*& error) {
  if (error == nullptr) return {};
  std::string message = error->message != nullptr ? error->message : "unknown error";
  g_clear_error(&error);
  return message;
}

}  // namespace dartcatch::aravis::detail
