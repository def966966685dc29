#pragma once
// Exceptions are for the I/O and configuration edges only (conventions §5):
// a corrupt file, a bad key. The app catches them and prints the message.
#include <stdexcept>
#include <string>

namespace pickcell {

class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A file that cannot be read or is not what it claims to be. The message
// always names the file.
class FileError : public Error {
  public:
    FileError(const std::string& path, const std::string& what)
        : Error(path + ": " + what), path_(path) {}
    const std::string& path() const { return path_; }

  private:
    std::string path_;
};

}  // namespace pickcell

namespace pickcell {

// A configuration that cannot be used: unknown key, wrong type, out of range.
class ConfigError : public Error {
  public:
    using Error::Error;
};

}  // namespace pickcell
