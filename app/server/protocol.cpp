#include "app/server/protocol.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace pickcell {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::string upper(std::string s) {
    for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    return s;
}

// Fixed decimals: replies must be byte-identical for identical results.
std::string fixed(double v, int decimals = 4) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v == 0.0 ? 0.0 : v);  // no "-0.0000"
    return buf;
}

double rounded(double v, int decimals = 4) { return std::stod(fixed(v, decimals)); }

// CSV fields must not contain the separator.
std::string csvSafe(std::string s) {
    for (char& ch : s) {
        if (ch == ',' || ch == '\n' || ch == '\r') ch = ' ';
    }
    return s;
}

const char* conventionName(RotationConvention c) {
    switch (c) {
        case RotationConvention::kXyzDeg:
            return "xyz_deg";
        case RotationConvention::kZyxDeg:
            return "zyx_deg";
        case RotationConvention::kQuaternion:
            return "quaternion";
        case RotationConvention::kRotVec:
            return "rotvec";
    }
    return "?";
}

nlohmann::json poseJson(const Eigen::Isometry3d& T, RotationConvention c) {
    nlohmann::json rotation = nlohmann::json::array();
    for (double v : rotationValues(T.rotation(), c)) rotation.push_back(rounded(v, 6));
    return {{"x", rounded(T.translation().x())},
            {"y", rounded(T.translation().y())},
            {"z", rounded(T.translation().z())},
            {"rotation", rotation}};
}

// The pose a robot goes to: the first grasp of the template, else the part.
const Eigen::Isometry3d& robotTarget(const RobotPick& p) {
    return p.T_robot_grasps.empty() ? p.T_robot_part : p.T_robot_grasps.front();
}

}  // namespace

std::optional<Request> parseRequest(const std::string& raw, std::string* why) {
    std::string line = raw;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) {
        line.pop_back();
    }
    std::istringstream in(line);
    std::string word, arg, extra;
    in >> word >> arg >> extra;
    word = upper(word);
    auto fail = [&](const std::string& reason) -> std::optional<Request> {
        if (why) *why = reason;
        return std::nullopt;
    };
    if (!extra.empty()) return fail("too many arguments");
    for (char ch : line) {
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t') return fail("control character");
    }
    Request r;
    const bool no_arg = arg.empty();
    if (word == "TRIGGER" && no_arg)
        r.verb = Verb::kTrigger;
    else if (word == "RESULT" && no_arg)
        r.verb = Verb::kResult;
    else if (word == "STATUS" && no_arg)
        r.verb = Verb::kStatus;
    else if (word == "PING" && no_arg)
        r.verb = Verb::kPing;
    else if (word == "QUIT" && no_arg)
        r.verb = Verb::kQuit;
    else if (word == "PICKED") {
        if (arg.empty() || arg.size() > 9 ||
            arg.find_first_not_of("0123456789") != std::string::npos) {
            return fail("PICKED needs a pick id (a positive integer)");
        }
        r.verb = Verb::kPicked;
        r.pick_id = std::stoi(arg);
        if (r.pick_id <= 0) return fail("PICKED needs a pick id (a positive integer)");
    } else if (word == "FORMAT") {
        const std::string f = upper(arg);
        if (f != "JSON" && f != "CSV") return fail("FORMAT takes JSON or CSV");
        r.verb = Verb::kFormat;
        r.format = f == "JSON" ? ReplyFormat::kJson : ReplyFormat::kCsv;
    } else if (word.empty()) {
        return fail("empty line");
    } else if (word == "TRIGGER" || word == "RESULT" || word == "STATUS" || word == "PING" ||
               word == "QUIT") {
        return fail(word + " takes no argument");
    } else {
        return fail("unknown command '" + word.substr(0, 32) + "'");
    }
    return r;
}

std::optional<RotationConvention> parseRotationConvention(const std::string& name) {
    if (name == "xyz_deg") return RotationConvention::kXyzDeg;
    if (name == "zyx_deg") return RotationConvention::kZyxDeg;
    if (name == "quaternion") return RotationConvention::kQuaternion;
    if (name == "rotvec") return RotationConvention::kRotVec;
    return std::nullopt;
}

std::vector<double> rotationValues(const Eigen::Matrix3d& R, RotationConvention c) {
    switch (c) {
        case RotationConvention::kXyzDeg: {
            // R = Rx(a) Ry(b) Rz(c): R(0,2) = sin b; R(1,2) = -sin a cos b; R(0,1) = -cos b sin c.
            const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
            const double a = std::atan2(-R(1, 2), R(2, 2));
            const double cc = std::atan2(-R(0, 1), R(0, 0));
            return {a * kRadToDeg, b * kRadToDeg, cc * kRadToDeg};
        }
        case RotationConvention::kZyxDeg: {
            // R = Rz(a) Ry(b) Rx(c): R(2,0) = -sin b; R(1,0)/R(0,0) = tan a; R(2,1)/R(2,2) = tan c.
            const double b = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
            const double a = std::atan2(R(1, 0), R(0, 0));
            const double cc = std::atan2(R(2, 1), R(2, 2));
            return {a * kRadToDeg, b * kRadToDeg, cc * kRadToDeg};
        }
        case RotationConvention::kQuaternion: {
            Eigen::Quaterniond q(R);
            q.normalize();
            if (q.w() < 0) q.coeffs() *= -1.0;  // one of the two equal quaternions, w >= 0
            return {q.w(), q.x(), q.y(), q.z()};
        }
        case RotationConvention::kRotVec: {
            const Eigen::AngleAxisd aa(R);
            const Eigen::Vector3d v = aa.axis() * aa.angle();
            return {v.x(), v.y(), v.z()};
        }
    }
    return {};
}

std::string formatCycleReply(const char* verb, const CycleReport& report, ReplyFormat f,
                             RotationConvention c) {
    if (!report.ok) return formatErrorReply("CYCLE", report.error, f);
    if (f == ReplyFormat::kCsv) {
        // PICKS,<cycle>,<n>{,<id>,<part>,<x>,<y>,<z>,<r1>,<r2>,<r3>[,<r4>],<OF>,<EF>}
        std::string out =
            "PICKS," + std::to_string(report.cycle) + "," + std::to_string(report.picks.size());
        for (const RobotPick& p : report.picks) {
            const Eigen::Isometry3d& T = robotTarget(p);
            out += "," + std::to_string(p.id) + "," + csvSafe(p.part);
            for (int k = 0; k < 3; ++k) out += "," + fixed(T.translation()[k]);
            for (double v : rotationValues(T.rotation(), c)) out += "," + fixed(v, 6);
            out += "," + fixed(p.overlap_percent, 2) + "," + fixed(p.error_mm);
        }
        return out;
    }
    nlohmann::json picks = nlohmann::json::array();
    for (const RobotPick& p : report.picks) {
        nlohmann::json grasps = nlohmann::json::array();
        for (const Eigen::Isometry3d& g : p.T_robot_grasps) grasps.push_back(poseJson(g, c));
        picks.push_back({{"id", p.id},
                         {"part", p.part},
                         {"template", p.template_id},
                         {"overlap_percent", rounded(p.overlap_percent, 2)},
                         {"error_mm", rounded(p.error_mm)},
                         {"pose", poseJson(p.T_robot_part, c)},
                         {"grasps", grasps}});
    }
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& [name, ms] : report.stage_ms) stages[name] = rounded(ms, 3);
    const nlohmann::json j = {{"reply", "picks"},
                              {"command", verb},
                              {"cycle", report.cycle},
                              {"source", report.source},
                              {"calibration", report.calibration},
                              {"rotation", conventionName(c)},
                              {"picks", picks},
                              {"stage_ms", stages}};
    return j.dump();
}

std::string formatStatusReply(bool busy, int cycles, const std::string& last_error, ReplyFormat f) {
    if (f == ReplyFormat::kCsv) {
        return std::string("STATUS,") + (busy ? "BUSY" : "IDLE") + "," + std::to_string(cycles) +
               "," + csvSafe(last_error);
    }
    return nlohmann::json{{"reply", "status"},
                          {"state", busy ? "busy" : "idle"},
                          {"cycles", cycles},
                          {"last_error", last_error}}
        .dump();
}

std::string formatOkReply(const char* verb, const std::string& detail, ReplyFormat f) {
    if (f == ReplyFormat::kCsv) return std::string("OK,") + verb + "," + csvSafe(detail);
    return nlohmann::json{{"reply", "ok"}, {"command", verb}, {"detail", detail}}.dump();
}

std::string formatErrorReply(const std::string& code, const std::string& message, ReplyFormat f) {
    if (f == ReplyFormat::kCsv) return "ERR," + code + "," + csvSafe(message);
    // nlohmann::json refuses invalid UTF-8 with an exception; replace it instead.
    return nlohmann::json{{"reply", "error"}, {"code", code}, {"message", message}}.dump(
        -1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace pickcell
