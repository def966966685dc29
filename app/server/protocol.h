#pragma once
// The cell server's line protocol (docs/robot-protocol.md): one request per
// line, one reply per line, JSON or a fixed comma-separated form.
#include <optional>
#include <string>

#include "app/server/cycle_report.h"

namespace pickcell {

enum class Verb { kTrigger, kResult, kPicked, kStatus, kPing, kFormat, kQuit };
enum class ReplyFormat { kJson, kCsv };
enum class RotationConvention { kXyzDeg, kZyxDeg, kQuaternion, kRotVec };

struct Request {
    Verb verb = Verb::kPing;
    int pick_id = 0;                          // PICKED <id>
    ReplyFormat format = ReplyFormat::kJson;  // FORMAT JSON|CSV
};

// nullopt and a reason for anything that is not exactly one known request.
std::optional<Request> parseRequest(const std::string& line, std::string* why);

std::optional<RotationConvention> parseRotationConvention(const std::string& name);

// The rotation of R in the convention, as the robot expects the numbers:
//   xyz_deg     (a, b, c) with R = Rx(a) Ry(b) Rz(c), degrees (Staubli style)
//   zyx_deg     (a, b, c) with R = Rz(a) Ry(b) Rx(c), degrees (KUKA A, B, C)
//   quaternion  (w, x, y, z), w >= 0 (ABB style)
//   rotvec      axis * angle in radians (UR style)
std::vector<double> rotationValues(const Eigen::Matrix3d& R, RotationConvention c);

// Replies. Every reply is one line without the trailing newline.
std::string formatCycleReply(const char* verb, const CycleReport& report, ReplyFormat f,
                             RotationConvention c);
std::string formatStatusReply(bool busy, int cycles, const std::string& last_error, ReplyFormat f);
std::string formatOkReply(const char* verb, const std::string& detail, ReplyFormat f);
std::string formatErrorReply(const std::string& code, const std::string& message, ReplyFormat f);

}  // namespace pickcell
