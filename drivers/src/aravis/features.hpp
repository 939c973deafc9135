#pragma once
// GenICam feature access with errors that name the camera and the feature: every set checks
// that the feature exists, that an enumeration has the entry, and that a number is in the
// camera's range, before writing it (Aravis itself does not range-check by default).
#include <arv.h>

#include <string>
#include <vector>

#include "dartcatch/drivers/error.hpp"

namespace dartcatch::aravis::detail {

class Features {
 public:
  Features(ArvCamera* camera, std::string who) : camera_(camera), who_(std::move(who)) {}

  const std::string& who() const { return who_; }
  bool has(const char* feature) const;
  // The first of `candidates` the camera has; "" when none.
  std::string first_of(const std::vector<const char*>& candidates) const;
  std::vector<std::string> entries(const char* feature) const;

  Result<void> set_enum(const char* feature, const std::string& value) const;
  Result<void> set_float(const char* feature, double value, const char* unit = "") const;
  Result<void> set_integer(const char* feature, std::int64_t value) const;
  Result<void> set_boolean(const char* feature, bool value) const;
  Result<void> execute(const char* feature) const;
  Result<std::int64_t> get_integer(const char* feature) const;
  Result<void> integer_bounds(const char* feature, std::int64_t& lo, std::int64_t& hi) const;

  std::unexpected<Error> error(const char* feature, const std::string& what) const;

 private:
  ArvCamera* camera_;
  std::string who_;
};

}  // namespace dartcatch::aravis::detail
