#pragma once
#include <string>

namespace pickcell {

// The current UTC time as ISO 8601 ("2026-12-14T04:28:18Z"), for the
// informative time stamps of files and histories.
std::string utcNowIso8601();

}  // namespace pickcell
