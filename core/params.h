#pragma once
// How a Params struct describes its fields, once, for every consumer.
//
// Each Params struct of a stage has a member
//     template <class V> void visit(V& v) {
//         v.number("neighbours", neighbours, "n nearest neighbours", 1, 200, "points");
//         v.flag("enabled", enabled, "run this stage");
//         v.choice("method", method, "plate model", {"zmax", "plane"});
//         v.list("T_robot_world", T, "row-major 4x4", 16);
//     }
// The defaults stay in the struct; the config loader (app/), the default-file
// printer and isValid() below are visitors, so a field added to a struct is
// loaded, validated and documented without touching anything else.
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

namespace pickcell {

// Checks every field against its declared range; the first violation wins.
class RangeChecker {
  public:
    template <class T>
    void number(const char* key, const T& value, const char*, T min, T max, const char* = "") {
        if (!error_.empty()) return;
        if (!(value >= min && value <= max)) {  // also rejects NaN
            std::ostringstream s;
            s << "'" << key << "' = " << value << " is outside [" << min << ", " << max << "]";
            error_ = s.str();
        }
    }
    void flag(const char*, const bool&, const char*) {}
    void choice(const char* key, const std::string& value, const char*,
                std::initializer_list<const char*> allowed) {
        if (!error_.empty()) return;
        for (const char* a : allowed) {
            if (value == a) return;
        }
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        error_ = std::string("'") + key + "' = '" + value + "' is not one of: " + list;
    }
    void text(const char*, const std::string&, const char*) {}
    void list(const char* key, const std::vector<double>& value, const char*, std::size_t length) {
        if (!error_.empty() || value.size() == length) return;
        error_ = std::string("'") + key + "' needs " + std::to_string(length) + " numbers, has " +
                 std::to_string(value.size());
    }
    const std::string& error() const { return error_; }

  private:
    std::string error_;
};

// True if every field of p lies in its declared range; otherwise false and,
// if error is given, a message naming the key, the value and the range.
template <class P>
bool isValid(const P& p, std::string* error = nullptr) {
    RangeChecker checker;
    const_cast<P&>(p).visit(checker);  // visit() only reads through a RangeChecker
    if (error) *error = checker.error();
    return checker.error().empty();
}

}  // namespace pickcell
