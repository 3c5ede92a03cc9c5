#pragma once
// Stevens & Lewis low-fidelity F-16 data (B. L. Stevens, F. L. Lewis, E. N. Johnson,
// "Aircraft Control and Simulation", Wiley, 2nd/3rd ed., sec. 3.5 / App. A listings;
// original data NASA TP-1538, 1979), loaded from deploy/data/f16_stevens_lewis.json.
//
// The file is in the book's units (ft, slug, lbf, deg for table look-ups). It is
// converted ONCE, here, to SI: masses [kg], lengths [m], inertias [kg m^2], engine
// angular momentum [kg m^2/s], thrust [N], table altitudes [m]. The aerodynamic tables
// stay dimensionless and are still indexed by angles in degrees (as the book does).
//
// Valid range of the tables (file "validity"): alpha -10..45 deg, |beta| <= 30 deg,
// Mach 0..1, altitude 0..50000 ft; look-ups extrapolate linearly beyond the grid, as the
// book FORTRAN does ("interpolation_rule").
#include <array>
#include <string>
#include <vector>

namespace aar::receiver {

// Exact unit conversions (NIST SP 811).
constexpr double kFt = 0.3048;                    // [m/ft]
constexpr double kLbf = 4.4482216152605;          // [N/lbf]
constexpr double kSlug = kLbf / kFt;              // [kg/slug] = 14.5939...
constexpr double kSlugFt2 = kSlug * kFt * kFt;    // [kg m^2 / (slug ft^2)]
constexpr double kSlugPerFt3 = kSlug / (kFt * kFt * kFt);  // [(kg/m^3) / (slug/ft^3)]
constexpr double kDeg = 57.29578;                 // [deg/rad] as in the book (subroutine F)

/// A table on a uniform grid, rows x cols, value(i_row, i_col).
struct Table2 {
  double row0 = 0, drow = 1;  // first breakpoint and spacing of the row variable
  double col0 = 0, dcol = 1;  // same, column variable
  int rows = 0, cols = 0;
  std::vector<double> v;      // row-major
  /// Bilinear interpolation, linear extrapolation outside the grid (book rule).
  double operator()(double row_x, double col_x) const;
};

struct Table1 {
  double x0 = 0, dx = 1;
  std::vector<double> v;
  double operator()(double x) const;
};

struct F16Data {
  // Mass properties, SI.
  double mass_kg = 0;
  double g = 0;         // [m/s^2] the book's 32.17 ft/s^2 (used in the equations of motion)
  double Jx = 0, Jy = 0, Jz = 0, Jxz = 0;  // [kg m^2], Jxz as in the book equations
  double heng = 0;      // [kg m^2/s] engine angular momentum along +x body
  // Rounded 1st-edition inertia constants c1..c9 (book units as printed; the model
  // converts c3, c4, c7, c9 by 1/kSlugFt2). Only for regression against Table 3.5-2.
  std::array<double, 9> c_rounded{};
  // Geometry, SI.
  double S = 0, b = 0, cbar = 0;   // [m^2], [m], [m]
  double xcg_ref = 0.35;           // aero moment reference, fraction of cbar
  // Control limits [deg] (book function headers).
  double el_limit_deg = 25, ail_limit_deg = 21.5, rdr_limit_deg = 30;
  // Aerodynamic tables (dimensionless; rows/cols in deg).
  Table1 damp[9];  // CXq, CYr, CYp, CZq, Clr, Clp, Cmq, Cnr, Cnp vs alpha_deg
  Table2 cx, cm;   // (el_deg, alpha_deg)
  Table1 cz0;      // alpha_deg
  double cy_beta = -0.02, cy_ail = 0.021, cy_ail_norm = 20, cy_rdr = 0.086, cy_rdr_norm = 30;
  double cz_el = -0.19, cz_el_norm = 25, cz_beta_scale = 57.3;
  Table2 cl, cn;              // (|beta|_deg, alpha_deg), odd in beta
  Table2 dlda, dldr, dnda, dndr;  // (beta_deg signed, alpha_deg)
  // Engine: thrust tables [N] on (Mach, altitude [m]).
  Table2 t_idle, t_mil, t_max;
};

/// Loads and converts the data file. Throws std::runtime_error naming the file and the
/// missing/malformed key.
F16Data load_f16_data(const std::string& path);

/// The default data file (compile definition from ${AAR_DATA_DIR}).
std::string default_f16_data_path();

}  // namespace aar::receiver
