#pragma once
// An FMU file: a zip archive (libzip) with modelDescription.xml, binaries/<platform>/,
// resources/ (FMI 2.0 section 2.4). DDS-free.
#include <filesystem>
#include <string>
#include <vector>

struct zip;

namespace aar::fmu {

class Archive {
 public:
  /// Opens the zip at `path`; throws FmuError if it does not exist or is not a zip.
  explicit Archive(const std::string& path);
  ~Archive();
  Archive(const Archive&) = delete;
  Archive& operator=(const Archive&) = delete;

  const std::string& path() const { return path_; }
  /// Entry names as stored ("binaries/linux64/x.so", "resources/", ...).
  std::vector<std::string> entries() const;
  bool has(const std::string& entry) const;
  /// Contents of one entry; throws FmuError if absent or unreadable.
  std::string read(const std::string& entry) const;
  /// Writes every entry below `dir` (which must exist). Refuses entries whose names are
  /// absolute or contain ".." (they would land outside `dir`).
  void extract_to(const std::filesystem::path& dir) const;

 private:
  std::string path_;
  zip* z_ = nullptr;
};

}  // namespace aar::fmu
