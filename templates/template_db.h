#pragma once
// The template database: a folder an integrator can read, diff and version.
//
//   db/templates.yaml    the index: one entry per template (docs/formats.md)
//   db/<part>-<id>.pcd   each template's organised cut, binary PCD (lossless)
//   db/<part>-<id>-silhouette.pcd   its model silhouette, if known (unorganised)
//   db/<part>-<id>-body.pcd         the rest of its model surface, if known (unorganised)
//
// Loading validates every entry and names the bad one; every write goes
// through a temporary file and a rename, template file first, index last, so a
// crash leaves the previous database intact.
#include <string>
#include <vector>

#include "templates/template.h"

namespace pickcell {

struct TemplateEntry {
    Template tmpl;
    std::string file;             // file name inside the database folder
    std::string silhouette_file;  // ... of Template::silhouette, empty if none
    std::string body_file;        // ... of Template::body, empty if none
    std::string face;             // viewpoint / resting face, free text ("top", "side-2")
    std::string source;           // recording or mesh it was taught from
    std::string created;          // ISO 8601 UTC
    std::string pickcell_version;
};

class TemplateDatabase {
  public:
    // Loads and validates dir/templates.yaml and every template file. Throws
    // FileError naming the file, the entry and the problem.
    static TemplateDatabase open(const std::string& dir);
    // Opens dir if it holds a database, else starts an empty one there.
    static TemplateDatabase openOrCreate(const std::string& dir);

    const std::string& dir() const { return dir_; }
    const std::vector<TemplateEntry>& entries() const { return entries_; }
    std::vector<Template> templates() const;

    // Assigns the next free id (returned), writes the template file, then the index.
    int add(TemplateEntry entry);
    // Removes the entry and its file; throws Error if there is no such id.
    void remove(int id);

  private:
    void writeIndex() const;

    std::string dir_;
    std::vector<TemplateEntry> entries_;
};

// Grasp text of the CLI and the index: "x,y,z,roll,pitch,yaw" in mm and
// degrees, R = Rz(yaw) Ry(pitch) Rx(roll), 17 digits (exact). nullopt on malformed text.
std::optional<Eigen::Isometry3d> parseGrasp(const std::string& text);
std::string formatGrasp(const Eigen::Isometry3d& T);

}  // namespace pickcell
