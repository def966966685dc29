#include "templates/template.h"

namespace pickcell {

std::optional<Symmetry> parseSymmetry(const std::string& text, const Eigen::Vector3d& point) {
    Symmetry s;
    s.point = point;
    if (text == "none") return s;
    const auto colon = text.find(':');
    if (colon == std::string::npos || colon + 2 != text.size()) return std::nullopt;
    const char a = text[colon + 1];
    if (a == 'x') {
        s.axis = Eigen::Vector3d::UnitX();
    } else if (a == 'y') {
        s.axis = Eigen::Vector3d::UnitY();
    } else if (a == 'z') {
        s.axis = Eigen::Vector3d::UnitZ();
    } else {
        return std::nullopt;
    }
    const std::string kind = text.substr(0, colon);
    if (kind == "continuous") {
        s.kind = Symmetry::Kind::kContinuous;
        return s;
    }
    if (kind.size() < 2 || kind[0] != 'c') return std::nullopt;
    int order = 0;
    for (std::size_t i = 1; i < kind.size(); ++i) {
        if (kind[i] < '0' || kind[i] > '9' || order > 1000) return std::nullopt;
        order = order * 10 + (kind[i] - '0');
    }
    if (order < 2) return std::nullopt;
    s.kind = Symmetry::Kind::kCyclic;
    s.order = order;
    return s;
}

std::string toString(const Symmetry& s) {
    if (s.kind == Symmetry::Kind::kNone) return "none";
    const Eigen::Vector3d& a = s.axis;
    const char* axis = a.x() > 0.5 ? "x" : a.y() > 0.5 ? "y" : "z";
    if (s.kind == Symmetry::Kind::kContinuous) return std::string("continuous:") + axis;
    return "c" + std::to_string(s.order) + ":" + axis;
}

std::vector<Eigen::Vector3f> templatePoints(const Template& t) {
    std::vector<Eigen::Vector3f> out;
    out.reserve(t.map.size() + t.points.size());
    for (const Point3f& p : t.map.cells()) {
        if (p.valid()) out.emplace_back(p.x, p.y, p.z);
    }
    out.insert(out.end(), t.points.begin(), t.points.end());
    return out;
}

}  // namespace pickcell
