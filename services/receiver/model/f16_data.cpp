#include "f16_data.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#ifndef AAR_F16_DATA_FILE
#define AAR_F16_DATA_FILE "deploy/data/f16_stevens_lewis.json"
#endif

namespace aar::receiver {

namespace {

// Book rule (f16_stevens_lewis.json, aero.interpolation_rule.cpp_equivalent):
// i = clamp(floor((x - x0)/dx), 0, n-2); f = (x - x_i)/dx, f may leave [0, 1].
inline void locate(double x, double x0, double dx, int n, int& i, double& f) {
  double s = (x - x0) / dx;
  i = static_cast<int>(std::floor(s));
  i = std::clamp(i, 0, n - 2);
  f = s - i;
}

using json = nlohmann::json;

const json& at(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw std::runtime_error(where + ": key '" + key + "' missing");
  return j.at(key);
}

Table1 table1(const json& values, double x0, double dx) {
  Table1 t;
  t.x0 = x0;
  t.dx = dx;
  for (const auto& v : values) t.v.push_back(v.get<double>());
  return t;
}

Table2 table2(const json& rows, double row0, double drow, double col0, double dcol,
              const std::string& where, double scale = 1.0) {
  Table2 t;
  t.row0 = row0;
  t.drow = drow;
  t.col0 = col0;
  t.dcol = dcol;
  t.rows = static_cast<int>(rows.size());
  t.cols = t.rows > 0 ? static_cast<int>(rows[0].size()) : 0;
  for (const auto& r : rows) {
    if (static_cast<int>(r.size()) != t.cols) throw std::runtime_error(where + ": ragged table");
    for (const auto& v : r) t.v.push_back(v.get<double>() * scale);
  }
  if (t.rows < 2 || t.cols < 2) throw std::runtime_error(where + ": table smaller than 2x2");
  return t;
}

}  // namespace

double Table1::operator()(double x) const {
  int i;
  double f;
  locate(x, x0, dx, static_cast<int>(v.size()), i, f);
  return v[i] + f * (v[i + 1] - v[i]);
}

double Table2::operator()(double rx, double cx_) const {
  int i, j;
  double fr, fc;
  locate(rx, row0, drow, rows, i, fr);
  locate(cx_, col0, dcol, cols, j, fc);
  const double* r0 = &v[static_cast<size_t>(i) * cols];
  const double* r1 = r0 + cols;
  double a = r0[j] + fc * (r0[j + 1] - r0[j]);
  double b = r1[j] + fc * (r1[j + 1] - r1[j]);
  return a + fr * (b - a);
}

std::string default_f16_data_path() { return AAR_F16_DATA_FILE; }

F16Data load_f16_data(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("F-16 data file '" + path +
                             "' cannot be opened (set receivers[].data_file or check deploy/data)");
  json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw std::runtime_error("F-16 data file '" + path + "': not valid JSON: " + e.what());
  }
  const std::string w = "F-16 data file '" + path + "'";
  F16Data d;
  const json& mp = at(j, "mass_properties", w);
  d.mass_kg = at(mp, "mass_slug", w).get<double>() * kSlug;
  d.g = at(mp, "g_ft_s2", w).get<double>() * kFt;
  d.Jx = at(mp, "Jx_slug_ft2", w).get<double>() * kSlugFt2;
  d.Jy = at(mp, "Jy_slug_ft2", w).get<double>() * kSlugFt2;
  d.Jz = at(mp, "Jz_slug_ft2", w).get<double>() * kSlugFt2;
  d.Jxz = at(mp, "Jxz_slug_ft2", w).get<double>() * kSlugFt2;
  d.heng = at(mp, "heng_slug_ft2_per_s", w).get<double>() * kSlugFt2;
  const json& rc = at(mp, "rounded_inertia_constants_1st_edition", w);
  const char* cn[9] = {"c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8", "c9"};
  for (int i = 0; i < 9; ++i) d.c_rounded[i] = at(rc, cn[i], w).get<double>();

  const json& geo = at(j, "geometry", w);
  d.S = at(geo, "S_ft2", w).get<double>() * kFt * kFt;
  d.b = at(geo, "b_ft", w).get<double>() * kFt;
  d.cbar = at(geo, "cbar_ft", w).get<double>() * kFt;
  d.xcg_ref = at(geo, "xcg_ref", w).get<double>();

  const json& lim = at(j, "control_limits_deg", w);
  d.el_limit_deg = at(lim, "elevator", w)[1].get<double>();
  d.ail_limit_deg = at(lim, "aileron", w)[1].get<double>();
  d.rdr_limit_deg = at(lim, "rudder", w)[1].get<double>();

  const json& aero = at(j, "aero", w);
  // Grids (checked against the file's breakpoints: uniform, first value and spacing).
  auto grid = [&](const json& bp, double x0, double dx, const char* name) {
    for (size_t i = 0; i < bp.size(); ++i)
      if (std::abs(bp[i].get<double>() - (x0 + dx * static_cast<double>(i))) > 1e-9)
        throw std::runtime_error(w + ": breakpoints '" + name + "' are not the book grid");
  };
  const json& bp = at(aero, "breakpoints", w);
  grid(at(bp, "alpha_deg", w), -10, 5, "alpha_deg");
  grid(at(bp, "elevator_deg", w), -24, 12, "elevator_deg");
  grid(at(bp, "beta_abs_deg", w), 0, 5, "beta_abs_deg");
  grid(at(bp, "beta_deg", w), -30, 10, "beta_deg");

  const json& damp = at(at(aero, "damping", w), "table_9x12", w);
  if (damp.size() != 9) throw std::runtime_error(w + ": damping table must have 9 rows");
  for (int i = 0; i < 9; ++i) d.damp[i] = table1(damp[i], -10, 5);
  d.cx = table2(at(at(aero, "CX", w), "data", w), -24, 12, -10, 5, w + " CX");
  d.cm = table2(at(at(aero, "Cm", w), "data", w), -24, 12, -10, 5, w + " Cm");
  const json& cy = at(aero, "CY", w);
  d.cy_beta = at(cy, "CY_beta_per_deg", w).get<double>();
  d.cy_ail = at(cy, "CY_dail", w).get<double>();
  d.cy_ail_norm = at(cy, "ail_normalization_deg", w).get<double>();
  d.cy_rdr = at(cy, "CY_drdr", w).get<double>();
  d.cy_rdr_norm = at(cy, "rdr_normalization_deg", w).get<double>();
  const json& cz = at(aero, "CZ", w);
  d.cz0 = table1(at(cz, "CZ0", w), -10, 5);
  d.cz_el = at(cz, "CZ_el_coefficient", w).get<double>();
  d.cz_el_norm = at(cz, "el_normalization_deg", w).get<double>();
  d.cz_beta_scale = at(cz, "beta_scale_deg", w).get<double>();
  d.cl = table2(at(at(aero, "Cl", w), "data", w), 0, 5, -10, 5, w + " Cl");
  d.cn = table2(at(at(aero, "Cn", w), "data", w), 0, 5, -10, 5, w + " Cn");
  d.dlda = table2(at(at(aero, "DLDA", w), "data", w), -30, 10, -10, 5, w + " DLDA");
  d.dldr = table2(at(at(aero, "DLDR", w), "data", w), -30, 10, -10, 5, w + " DLDR");
  d.dnda = table2(at(at(aero, "DNDA", w), "data", w), -30, 10, -10, 5, w + " DNDA");
  d.dndr = table2(at(at(aero, "DNDR", w), "data", w), -30, 10, -10, 5, w + " DNDR");

  const json& eng = at(j, "engine", w);
  const json& ebp = at(eng, "breakpoints", w);
  grid(at(ebp, "mach", w), 0, 0.2, "engine mach");
  grid(at(ebp, "altitude_ft", w), 0, 10000, "engine altitude_ft");
  // data[i_mach][i_altitude]; altitude spacing 10000 ft = 3048 m.
  d.t_idle = table2(at(eng, "thrust_idle_lbf", w), 0, 0.2, 0, 10000 * kFt, w + " idle", kLbf);
  d.t_mil = table2(at(eng, "thrust_mil_lbf", w), 0, 0.2, 0, 10000 * kFt, w + " mil", kLbf);
  d.t_max = table2(at(eng, "thrust_max_lbf", w), 0, 0.2, 0, 10000 * kFt, w + " max", kLbf);
  return d;
}

}  // namespace aar::receiver
