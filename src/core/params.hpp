// Reading the plain parameters Python hands the core (vicontrol/simulation/compiled.py builds
// them): a dict of numbers, strings, lists and float arrays.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vc {

namespace nb = nanobind;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

inline nb::handle item(const nb::dict& d, const char* key) {
  if (!d.contains(key)) throw std::invalid_argument(std::string("core parameters: missing key '") + key + "'");
  return d[key];
}
inline double num(const nb::dict& d, const char* key) {
  nb::handle h = item(d, key);
  return h.is_none() ? NaN : nb::cast<double>(h);
}
inline long integer(const nb::dict& d, const char* key) { return nb::cast<long>(item(d, key)); }
inline bool flag(const nb::dict& d, const char* key) { return nb::cast<bool>(item(d, key)); }
inline std::string text(const nb::dict& d, const char* key) { return nb::cast<std::string>(item(d, key)); }
inline Vec vec(const nb::dict& d, const char* key) { return nb::cast<Vec>(item(d, key)); }
inline RowMat mat(const nb::dict& d, const char* key) { return nb::cast<RowMat>(item(d, key)); }
inline nb::dict sub(const nb::dict& d, const char* key) { return nb::cast<nb::dict>(item(d, key)); }
inline bool has(const nb::dict& d, const char* key) { return d.contains(key) && !d[key].is_none(); }

}  // namespace vc
