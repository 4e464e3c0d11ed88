#include "coopnav/vision/calibration_io.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

namespace coopnav::vision {
namespace {

// Reads a YAML file; OpenCV's "%YAML:1.0" directive is not valid YAML 1.2, so directives are dropped.
YAML::Node load_yaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CalibrationError(path, "<file>", "cannot be opened");
  std::stringstream cleaned;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '%') continue;
    cleaned << line << '\n';
  }
  try {
    YAML::Node root = YAML::Load(cleaned.str());
    if (!root.IsMap()) throw CalibrationError(path, "<root>", "is not a YAML mapping");
    return root;
  } catch (const YAML::Exception& e) {
    throw CalibrationError(path, "<yaml>", std::string("is not valid YAML: ") + e.what());
  }
}

class Fields {
 public:
  explicit Fields(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw CalibrationError(path_, field, problem);
  }

  YAML::Node required(const YAML::Node& parent, const std::string& key, const std::string& field) const {
    const YAML::Node n = parent[key];
    if (!n) fail(field, "is missing");
    return n;
  }

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(field, "must be a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field, "must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(field, "must be finite");
    return v;
  }

  int positive_int(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    if (v < 1.0 || v > 1e6 || std::floor(v) != v) fail(field, "must be a positive integer");
    return static_cast<int>(v);
  }

  std::string text(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(field, "must be a string");
    return n.Scalar();
  }

  std::vector<double> numbers(const YAML::Node& n, const std::string& field) const {
    if (!n.IsSequence()) fail(field, "must be a list of numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < n.size(); ++i)
      out.push_back(number(n[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

  std::vector<double> numbers_of_size(const YAML::Node& n, const std::string& field, std::size_t size) const {
    auto v = numbers(n, field);
    if (v.size() != size)
      fail(field, "must have " + std::to_string(size) + " values, got " + std::to_string(v.size()));
    return v;
  }

  // {rows, cols, data} as used by OpenCV (with dt) and ROS; returns data in row-major order.
  std::vector<double> matrix(const YAML::Node& n, const std::string& field, int rows, int cols) const {
    if (!n.IsMap()) fail(field, "must be a matrix with rows, cols and data");
    const int r = positive_int(required(n, "rows", field + ".rows"), field + ".rows");
    const int c = positive_int(required(n, "cols", field + ".cols"), field + ".cols");
    if ((rows > 0 && r != rows) || (cols > 0 && c != cols))
      fail(field, "must be " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " +
                      std::to_string(r) + "x" + std::to_string(c));
    if (n["dt"] && text(n["dt"], field + ".dt") != "d" && n["dt"].Scalar() != "f")
      fail(field + ".dt", "must be 'd' or 'f'");
    return numbers_of_size(required(n, "data", field + ".data"), field + ".data",
                           static_cast<std::size_t>(r * c));
  }

  // A distortion vector stored either as a matrix (1xN or Nx1) or a plain list.
  std::vector<double> vector_any(const YAML::Node& n, const std::string& field) const {
    if (n.IsSequence()) return numbers(n, field);
    if (!n.IsMap()) fail(field, "must be a matrix or a list of numbers");
    const int r = positive_int(required(n, "rows", field + ".rows"), field + ".rows");
    const int c = positive_int(required(n, "cols", field + ".cols"), field + ".cols");
    if (r != 1 && c != 1) fail(field, "must be a row or column vector");
    return matrix(n, field, r, c);
  }

 private:
  std::string path_;
};

void set_intrinsics(const Fields& f, CameraModel& cam, const std::vector<double>& K,
                    const std::string& field) {
  if (K[1] != 0.0) f.fail(field, "skew must be zero");
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0)
    f.fail(field, "must be [fx 0 cx; 0 fy cy; 0 0 1]");
  cam.fx_px = K[0];
  cam.cx_px = K[2];
  cam.fy_px = K[4];
  cam.cy_px = K[5];
  if (cam.fx_px <= 0.0 || cam.fy_px <= 0.0) f.fail(field, "focal lengths must be positive");
}

DistortionModel parse_model(const Fields& f, const std::string& name, const std::string& field) {
  if (name == "plumb_bob" || name == "radtan" || name == "radial-tangential") return DistortionModel::radtan;
  if (name == "equidistant" || name == "fisheye" || name == "kannala_brandt")
    return DistortionModel::equidistant;
  if (name == "none") return DistortionModel::none;
  f.fail(field,
         "unsupported distortion model '" + name + "' (plumb_bob, radtan, equidistant, fisheye, none)");
}

void set_distortion(const Fields& f, CameraModel& cam, DistortionModel model, const std::vector<double>& d,
                    const std::string& field) {
  cam.distortion_model = model;
  cam.distortion = {};
  if (model == DistortionModel::none) {
    if (!d.empty()) f.fail(field, "must be empty for distortion model none");
    return;
  }
  const bool all_zero = std::all_of(d.begin(), d.end(), [](double v) { return v == 0.0; });
  if (model == DistortionModel::radtan) {
    if (d.empty() || all_zero) {
      cam.distortion_model = d.empty() ? DistortionModel::none : DistortionModel::radtan;
      return;
    }
    if (d.size() != 4 && d.size() != 5)
      f.fail(field, "radtan needs 4 or 5 coefficients (k1 k2 p1 p2 [k3]), got " + std::to_string(d.size()));
  } else if (d.size() != 4) {
    f.fail(field, "equidistant needs 4 coefficients (k1 k2 k3 k4), got " + std::to_string(d.size()));
  }
  for (std::size_t i = 0; i < d.size(); ++i) cam.distortion[i] = d[i];
}

void set_resolution(const Fields& f, CameraModel& cam, int w, int h, const std::string& field) {
  cam.width_px = w;
  cam.height_px = h;
  if (cam.cx_px < 0.0 || cam.cx_px > w || cam.cy_px < 0.0 || cam.cy_px > h)
    f.fail(field,
           "principal point lies outside the " + std::to_string(w) + "x" + std::to_string(h) + " image");
}

Eigen::Matrix3d rotation(const Fields& f, const std::vector<double>& rm, const std::string& field) {
  Eigen::Matrix3d R;
  R << rm[0], rm[1], rm[2], rm[3], rm[4], rm[5], rm[6], rm[7], rm[8];
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0.0)
    f.fail(field, "rotation part is not a rotation matrix");
  // Re-orthonormalise the few 1e-6 a calibration file's printed digits leave.
  return Eigen::Quaterniond(R).normalized().toRotationMatrix();
}

void finish(const Fields& f, const CameraModel& cam) {
  if (auto problem = validate(cam)) f.fail("<model>", *problem);
}

}  // namespace

CalibrationError::CalibrationError(const std::string& path, const std::string& field,
                                   const std::string& problem)
    : std::runtime_error(path + ": field '" + field + "' " + problem), field_(field) {}

CameraModel read_opencv_calibration(const std::string& path) {
  const Fields f(path);
  const YAML::Node root = load_yaml(path);
  CameraModel cam;
  set_intrinsics(f, cam, f.matrix(f.required(root, "camera_matrix", "camera_matrix"), "camera_matrix", 3, 3),
                 "camera_matrix");
  const DistortionModel model =
      root["distortion_model"]
          ? parse_model(f, f.text(root["distortion_model"], "distortion_model"), "distortion_model")
          : DistortionModel::radtan;
  set_distortion(f, cam, model,
                 f.vector_any(f.required(root, "distortion_coefficients", "distortion_coefficients"),
                              "distortion_coefficients"),
                 "distortion_coefficients");
  set_resolution(f, cam, f.positive_int(f.required(root, "image_width", "image_width"), "image_width"),
                 f.positive_int(f.required(root, "image_height", "image_height"), "image_height"),
                 "camera_matrix");
  if (root["C_bc"]) {
    cam.C_bc_cv = rotation(f, f.matrix(root["C_bc"], "C_bc", 3, 3), "C_bc");
    cam.extrinsics_from_file = true;
  }
  if (root["r_sc_b_m"]) {
    const auto r = f.vector_any(root["r_sc_b_m"], "r_sc_b_m");
    if (r.size() != 3) f.fail("r_sc_b_m", "must have 3 values");
    cam.r_sc_b_m = {r[0], r[1], r[2]};
    cam.extrinsics_from_file = true;
  }
  if (root["time_offset_s"])
    cam.time_offset_ns = std::llround(f.number(root["time_offset_s"], "time_offset_s") * 1e9);
  finish(f, cam);
  return cam;
}

CameraModel read_ros_camera_info(const std::string& path) {
  const Fields f(path);
  const YAML::Node root = load_yaml(path);
  CameraModel cam;
  set_intrinsics(f, cam, f.matrix(f.required(root, "camera_matrix", "camera_matrix"), "camera_matrix", 3, 3),
                 "camera_matrix");
  const std::string model =
      f.text(f.required(root, "distortion_model", "distortion_model"), "distortion_model");
  if (model == "rational_polynomial") f.fail("distortion_model", "rational_polynomial is not supported");
  set_distortion(f, cam, parse_model(f, model, "distortion_model"),
                 f.vector_any(f.required(root, "distortion_coefficients", "distortion_coefficients"),
                              "distortion_coefficients"),
                 "distortion_coefficients");
  set_resolution(f, cam, f.positive_int(f.required(root, "image_width", "image_width"), "image_width"),
                 f.positive_int(f.required(root, "image_height", "image_height"), "image_height"),
                 "camera_matrix");
  finish(f, cam);
  return cam;
}

CameraModel read_kalibr_camchain(const std::string& path, const std::string& camera) {
  const Fields f(path);
  const YAML::Node root = load_yaml(path);
  const YAML::Node c = f.required(root, camera, camera);
  if (!c.IsMap()) f.fail(camera, "must be a mapping");
  const std::string p = camera + ".";
  const std::string camera_model =
      f.text(f.required(c, "camera_model", p + "camera_model"), p + "camera_model");
  if (camera_model != "pinhole") f.fail(p + "camera_model", "must be pinhole, got '" + camera_model + "'");
  const auto in = f.numbers_of_size(f.required(c, "intrinsics", p + "intrinsics"), p + "intrinsics", 4);
  CameraModel cam;
  cam.fx_px = in[0];
  cam.fy_px = in[1];
  cam.cx_px = in[2];
  cam.cy_px = in[3];
  if (cam.fx_px <= 0.0 || cam.fy_px <= 0.0) f.fail(p + "intrinsics", "focal lengths must be positive");
  const std::string model =
      f.text(f.required(c, "distortion_model", p + "distortion_model"), p + "distortion_model");
  set_distortion(
      f, cam, parse_model(f, model, p + "distortion_model"),
      f.numbers(f.required(c, "distortion_coeffs", p + "distortion_coeffs"), p + "distortion_coeffs"),
      p + "distortion_coeffs");
  const auto res = f.numbers_of_size(f.required(c, "resolution", p + "resolution"), p + "resolution", 2);
  if (res[0] < 1 || res[1] < 1 || std::floor(res[0]) != res[0] || std::floor(res[1]) != res[1])
    f.fail(p + "resolution", "must be two positive integers");
  set_resolution(f, cam, static_cast<int>(res[0]), static_cast<int>(res[1]), p + "intrinsics");
  if (c["T_cam_imu"]) {
    const std::string field = p + "T_cam_imu";
    const YAML::Node T = c["T_cam_imu"];
    if (!T.IsSequence() || T.size() != 4) f.fail(field, "must be a 4x4 list of rows");
    std::vector<double> m;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto row = f.numbers_of_size(T[i], field + "[" + std::to_string(i) + "]", 4);
      m.insert(m.end(), row.begin(), row.end());
    }
    if (m[12] != 0.0 || m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0)
      f.fail(field, "last row must be [0 0 0 1]");
    // p_cam = R p_imu + t: R is C_b^c; the camera origin in the body frame is -R^T t.
    cam.C_bc_cv = rotation(f, {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]}, field);
    cam.r_sc_b_m = -cam.C_bc_cv.transpose() * Eigen::Vector3d(m[3], m[7], m[11]);
    cam.extrinsics_from_file = true;
  }
  if (c["timeshift_cam_imu"])
    cam.time_offset_ns = std::llround(f.number(c["timeshift_cam_imu"], p + "timeshift_cam_imu") * 1e9);
  finish(f, cam);
  return cam;
}

CalibrationFormat detect_calibration_format(const std::string& path) {
  const YAML::Node root = load_yaml(path);
  for (const auto& kv : root)
    if (kv.second.IsMap() && kv.second["intrinsics"]) return CalibrationFormat::kalibr_camchain;
  const YAML::Node K = root["camera_matrix"];
  if (K && K.IsMap() && K["dt"]) return CalibrationFormat::opencv_yaml;
  if (K && root["distortion_model"] && root["distortion_coefficients"])
    return CalibrationFormat::ros_camera_info;
  if (K) return CalibrationFormat::opencv_yaml;
  throw CalibrationError(path, "camera_matrix",
                         "is missing and no Kalibr camera (camN.intrinsics) is present");
}

CameraModel read_calibration(const std::string& path) {
  switch (detect_calibration_format(path)) {
    case CalibrationFormat::kalibr_camchain:
      return read_kalibr_camchain(path);
    case CalibrationFormat::ros_camera_info:
      return read_ros_camera_info(path);
    case CalibrationFormat::opencv_yaml:
      break;
  }
  return read_opencv_calibration(path);
}

}  // namespace coopnav::vision
