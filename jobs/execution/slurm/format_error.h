// Error for a malformed manifest / result / done-marker document: names the offending field.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace sievebench::jobs::slurm {

class FormatError : public std::runtime_error {
 public:
  // `pointer` is the RFC 6901 JSON Pointer of the offending field ("" = the whole document);
  // what() is "<pointer>: <detail>" ("(document)" for the root).
  FormatError(std::string pointer, std::string detail)
      : std::runtime_error((pointer.empty() ? std::string("(document)") : pointer) + ": " + detail),
        pointer_(std::move(pointer)),
        detail_(std::move(detail)) {}
  const std::string& pointer() const { return pointer_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string pointer_;
  std::string detail_;
};

}  // namespace sievebench::jobs::slurm
