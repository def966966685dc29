#pragma once
#include <string>

namespace pickcell {

// Writes the whole content to a temporary file beside path, flushes it, then
// renames it over path: a crash leaves either the old file or the new one,
// never half of one. Throws FileError.
void writeFileAtomically(const std::string& path, const std::string& content);

}  // namespace pickcell
