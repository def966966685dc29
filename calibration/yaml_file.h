#pragma once
// Opens a YAML file of the calibration readers (calibration.yaml, gauge.yaml)
// with one message per failure. Private to calibration/: only its .cpp files
// include it, so yaml-cpp stays out of the module's public headers.
#include <yaml-cpp/yaml.h>

#include <string>

#include "core/error.h"

namespace pickcell {

// The file's top-level mapping; throws FileError naming the file and `what`.
inline YAML::Node loadYamlMapping(const std::string& path, const std::string& what) {
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::BadFile&) {
        throw FileError(path, "cannot open the " + what);
    } catch (const YAML::Exception& e) {
        throw FileError(path, what + " is not valid YAML: " + e.what());
    }
    if (!root.IsMap()) throw FileError(path, what + ": expected a YAML mapping");
    return root;
}

}  // namespace pickcell
