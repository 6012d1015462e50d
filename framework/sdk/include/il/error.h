// Errors the user can act on: every message names the file (and line/column, key) it is about.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace il {

// Where a value came from: a spec file position, or a command-line override.
struct SourceLoc {
  std::string file;         // spec path, or "command line"
  int line = -1;            // 1-based; -1 when unknown
  int column = -1;          // 1-based
  std::string str() const;  // "file:line:col" (omits what is unknown)
};

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `s` with control characters shown as escapes (\n, \x00, ...), for quoting user input in messages.
std::string printable(const std::string& s);

// The message of an exception as a user should read it: without the C++ stack trace some
// libraries (libtorch's c10::Error) append to what().
std::string error_message(const std::exception& e);

// A problem with user input at a known place: rendered "file:line:col: key: message".
class SpecError : public Error {
 public:
  SpecError(SourceLoc loc, std::string key, std::string message);
  const SourceLoc& loc() const { return loc_; }
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  SourceLoc loc_;
  std::string key_, message_;
};

// All problems found in one spec or component (validation reports them together, not one per run).
class SpecErrors : public Error {
 public:
  explicit SpecErrors(std::vector<SpecError> errors);
  const std::vector<SpecError>& errors() const { return errors_; }

 private:
  std::vector<SpecError> errors_;
};

// "did you mean" helper: the closest candidate by edit distance, or "" if none is close.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace il
