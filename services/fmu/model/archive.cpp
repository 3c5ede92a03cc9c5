#include "archive.h"

#include <zip.h>

#include <fstream>

#include "model_description.h"

namespace aar::fmu {

Archive::Archive(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw FmuError("FMU '" + path + "': no such file (give the path of the .fmu, relative to the scenario file)");
  int err = 0;
  z_ = zip_open(path.c_str(), ZIP_RDONLY, &err);
  if (!z_) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    std::string why = zip_error_strerror(&ze);
    zip_error_fini(&ze);
    throw FmuError("FMU '" + path + "': not a zip archive (" + why + "); an FMU is a zip file");
  }
}

Archive::~Archive() {
  if (z_) zip_discard(z_);
}

std::vector<std::string> Archive::entries() const {
  std::vector<std::string> out;
  const zip_int64_t n = zip_get_num_entries(z_, 0);
  for (zip_int64_t i = 0; i < n; ++i)
    if (const char* name = zip_get_name(z_, static_cast<zip_uint64_t>(i), 0)) out.emplace_back(name);
  return out;
}

bool Archive::has(const std::string& entry) const { return zip_name_locate(z_, entry.c_str(), 0) >= 0; }

namespace {
std::string read_index(zip* z, zip_uint64_t i, const std::string& what) {
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(z, i, 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE)) throw FmuError(what + ": cannot stat the entry");
  zip_file_t* f = zip_fopen_index(z, i, 0);
  if (!f) throw FmuError(what + ": cannot open the entry (" + std::string(zip_strerror(z)) + ")");
  std::string data(static_cast<size_t>(st.size), '\0');
  zip_int64_t got = data.empty() ? 0 : zip_fread(f, data.data(), st.size);
  zip_fclose(f);
  if (got < 0 || static_cast<zip_uint64_t>(got) != st.size) throw FmuError(what + ": short read");
  return data;
}
}  // namespace

std::string Archive::read(const std::string& entry) const {
  const zip_int64_t i = zip_name_locate(z_, entry.c_str(), 0);
  if (i < 0) throw FmuError("FMU '" + path_ + "': has no " + entry);
  return read_index(z_, static_cast<zip_uint64_t>(i), "FMU '" + path_ + "': " + entry);
}

void Archive::extract_to(const std::filesystem::path& dir) const {
  const zip_int64_t n = zip_get_num_entries(z_, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* cname = zip_get_name(z_, static_cast<zip_uint64_t>(i), 0);
    if (!cname) continue;
    const std::string name = cname;
    const std::filesystem::path rel(name);
    bool bad = rel.is_absolute() || name.empty();
    for (const auto& part : rel) bad |= part == "..";
    if (bad) throw FmuError("FMU '" + path_ + "': entry '" + name + "' would be written outside the FMU's folder");
    const auto out = dir / rel;
    if (name.back() == '/') {
      std::filesystem::create_directories(out);
      continue;
    }
    std::filesystem::create_directories(out.parent_path());
    const std::string data = read_index(z_, static_cast<zip_uint64_t>(i), "FMU '" + path_ + "': " + name);
    std::ofstream f(out, std::ios::binary);
    f.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!f) throw FmuError("FMU '" + path_ + "': cannot write " + out.string());
  }
}

}  // namespace aar::fmu
