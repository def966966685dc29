#include "app/cell_config.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/params.h"
#include "core/version.h"

namespace pickcell {
namespace {

// Fills a Params struct from one YAML section, checking types and ranges and
// remembering which keys it knew, so the caller can reject the rest.
class YamlReader {
  public:
    YamlReader(const YAML::Node& section, std::string prefix)
        : section_(section), prefix_(std::move(prefix)) {}

    template <class T>
    void number(const char* key, T& value, const char* doc, T min, T max, const char* = "") {
        if (!take(key)) return;
        value = as<T>(key, "a number");
        RangeChecker check;
        check.number(full(key).c_str(), value, doc, min, max);
        if (!check.error().empty()) throw ConfigError(check.error());
    }
    void flag(const char* key, bool& value, const char*) {
        if (take(key)) value = as<bool>(key, "true or false");
    }
    void choice(const char* key, std::string& value, const char* doc,
                std::initializer_list<const char*> allowed) {
        if (!take(key)) return;
        value = as<std::string>(key, "a string");
        RangeChecker check;
        check.choice(full(key).c_str(), value, doc, allowed);
        if (!check.error().empty()) throw ConfigError(check.error());
    }
    void text(const char* key, std::string& value, const char*) {
        if (take(key)) value = as<std::string>(key, "a string");
    }
    void list(const char* key, std::vector<double>& value, const char* doc, std::size_t length) {
        if (!take(key)) return;
        value = as<std::vector<double>>(key, "a list of numbers");
        RangeChecker check;
        check.list(full(key).c_str(), value, doc, length);
        if (!check.error().empty()) throw ConfigError(check.error());
    }

    const std::set<std::string>& known() const { return known_; }

  private:
    std::string full(const char* key) const { return prefix_ + "." + key; }

    bool take(const char* key) {
        known_.insert(key);
        return static_cast<bool>(section_[key]);
    }

    template <class T>
    T as(const char* key, const char* expected) {
        const YAML::Node node = section_[key];
        try {
            return node.as<T>();
        } catch (const YAML::Exception&) {
            std::ostringstream s;
            s << "'" << full(key) << "' must be " << expected << ", got '" << YAML::Dump(node)
              << "'";
            throw ConfigError(s.str());
        }
    }

    YAML::Node section_;
    std::string prefix_;
    std::set<std::string> known_;
};

// Writes one section of the default file: every key with its comment.
class YamlWriter {
  public:
    explicit YamlWriter(std::ostringstream& out) : out_(out) {}

    template <class T>
    void number(const char* key, const T& value, const char* doc, T min, T max,
                const char* unit = "") {
        std::ostringstream range;
        range << "[" << min << ", " << max << "]" << (*unit ? " " : "") << unit;
        std::ostringstream v;
        v.precision(17);
        v << value;
        line(key, v.str(), doc, range.str());
    }
    void flag(const char* key, const bool& value, const char* doc) {
        line(key, value ? "true" : "false", doc, "true | false");
    }
    void choice(const char* key, const std::string& value, const char* doc,
                std::initializer_list<const char*> allowed) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : " | ") + a;
        line(key, value, doc, list);
    }
    void text(const char* key, const std::string& value, const char* doc) {
        line(key, "\"" + value + "\"", doc, "");
    }
    void list(const char* key, const std::vector<double>& value, const char* doc, std::size_t n) {
        std::ostringstream v;
        v << "[";
        for (std::size_t i = 0; i < value.size(); ++i) v << (i ? ", " : "") << value[i];
        v << "]";
        line(key, v.str(), doc, std::to_string(n) + " numbers");
    }

  private:
    void line(const char* key, const std::string& value, const char* doc,
              const std::string& range) {
        out_ << "  # " << doc << (range.empty() ? "" : " (" + range + ")") << "\n";
        out_ << "  " << key << ": " << value << "\n";
    }
    std::ostringstream& out_;
};

}  // namespace

CellConfig parseCellConfig(const std::string& yaml_text, const std::string& source) {
    YAML::Node root;
    try {
        root = YAML::Load(yaml_text);
    } catch (const YAML::Exception& e) {
        throw ConfigError(source + ": not valid YAML: " + e.what());
    }
    CellConfig config;
    if (root.IsNull()) return config;  // an empty file means all defaults
    if (!root.IsMap()) throw ConfigError(source + ": top level must be a map of sections");

    std::set<std::string> sections;
    try {
        config.forEachSection([&](const char* name, auto& params) {
            sections.insert(name);
            const YAML::Node section = root[name];
            if (!section || section.IsNull()) return;
            if (!section.IsMap()) throw ConfigError(std::string("'") + name + "' must be a map");
            YamlReader reader(section, name);
            params.visit(reader);
            for (const auto& kv : section) {
                const std::string key = kv.first.as<std::string>();
                if (!reader.known().count(key)) {
                    std::string list;
                    for (const std::string& k : reader.known())
                        list += (list.empty() ? "" : ", ") + k;
                    throw ConfigError("unknown key '" + std::string(name) + "." + key +
                                      "' (known: " + list + ")");
                }
            }
        });
    } catch (const ConfigError& e) {
        throw ConfigError(source + ": " + e.what());
    }
    for (const auto& kv : root) {
        const std::string name = kv.first.as<std::string>();
        if (!sections.count(name)) {
            std::string list;
            for (const std::string& s : sections) list += (list.empty() ? "" : ", ") + s;
            throw ConfigError(source + ": unknown section '" + name + "' (known: " + list + ")");
        }
    }
    return config;
}

CellConfig loadCellConfig(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw ConfigError(path + ": cannot open the configuration file");
    std::stringstream text;
    text << in.rdbuf();
    CellConfig config = parseCellConfig(text.str(), path);
    const std::filesystem::path calibration(config.calibration.file);
    if (!calibration.empty() && calibration.is_relative())
        config.calibration.file =
            (std::filesystem::path(path).parent_path() / calibration).string();
    return config;
}

std::string defaultCellConfigYaml() {
    std::ostringstream out;
    out << "# pickcell cell configuration (pickcell " << kVersion << ").\n"
        << "# Every key is optional; a missing key keeps the default shown here.\n"
        << "# Lengths in mm, angles in degrees, times as named. Written by\n"
        << "# 'pickcell config --print-defaults'.\n";
    CellConfig config;
    config.forEachSection([&](const char* name, auto& params) {
        out << "\n" << name << ":\n";
        YamlWriter writer(out);
        params.visit(writer);
    });
    return out.str();
}

}  // namespace pickcell
