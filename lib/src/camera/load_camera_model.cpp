#include "radcal/camera/load_camera_model.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace radcal::camera {
namespace {

Error MakeError(ErrorCode code, const std::filesystem::path& path, const std::string& what) {
  return Error{code, path.string() + ": " + what};
}

// OpenCV writes a "%YAML:1.0" directive, which is not YAML 1.x syntax; yaml-cpp needs it removed.
std::string StripOpenCvDirective(const std::string& text) {
  if (text.rfind("%YAML:", 0) != 0) return text;
  const std::size_t end_of_line = text.find('\n');
  return end_of_line == std::string::npos ? std::string() : text.substr(end_of_line);
}

Result<CameraModel> Validated(CameraModel model, const std::filesystem::path& path) {
  std::string why;
  if (!model.IsValid(&why)) return MakeError(ErrorCode::kInvalidArgument, path, why);
  return model;
}

// ---- OpenCV calibration YAML, read with cv::FileStorage ----------------------------------------

Result<int> ReadOpenCvInt(const cv::FileNode& root, const char* key,
                          const std::filesystem::path& path) {
  const cv::FileNode node = root[key];
  if (node.empty() || node.isNone()) {
    return MakeError(ErrorCode::kParseError, path, std::string("missing key '") + key + "'");
  }
  if (!node.isInt()) {
    return MakeError(ErrorCode::kParseError, path, std::string("'") + key + "' must be an integer");
  }
  return static_cast<int>(node);
}

Result<cv::Mat> ReadOpenCvMatrix(const cv::FileNode& root, const char* key,
                                 const std::filesystem::path& path) {
  const cv::FileNode node = root[key];
  if (node.empty() || node.isNone()) {
    return MakeError(ErrorCode::kParseError, path, std::string("missing key '") + key + "'");
  }
  cv::Mat matrix;
  try {
    node >> matrix;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kParseError, path,
                     std::string("'") + key + "' is not an opencv-matrix: " + e.msg);
  }
  if (matrix.empty() || matrix.channels() != 1) {
    return MakeError(ErrorCode::kParseError, path,
                     std::string("'") + key + "' is not a one-channel opencv-matrix");
  }
  cv::Mat as_double;
  matrix.convertTo(as_double, CV_64F);
  return as_double;
}

Result<CameraModel> ParseOpenCv(const std::string& text, const std::filesystem::path& path) {
  cv::FileStorage storage;
  try {
    storage.open(text,
                 cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kParseError, path, "not readable by cv::FileStorage: " + e.msg);
  }
  if (!storage.isOpened()) {
    return MakeError(ErrorCode::kParseError, path, "not readable by cv::FileStorage");
  }
  const cv::FileNode root = storage.root();

  CameraModel model;
  Result<int> width = ReadOpenCvInt(root, "image_width", path);
  if (!width) return width.error();
  Result<int> height = ReadOpenCvInt(root, "image_height", path);
  if (!height) return height.error();
  model.width_px = *width;
  model.height_px = *height;

  Result<cv::Mat> k = ReadOpenCvMatrix(root, "camera_matrix", path);
  if (!k) return k.error();
  if (k->rows != 3 || k->cols != 3) {
    return MakeError(ErrorCode::kParseError, path,
                     "camera_matrix must be 3 x 3, got " + std::to_string(k->rows) + " x " +
                         std::to_string(k->cols));
  }
  const cv::Mat& K = *k;
  model.fx_px = K.at<double>(0, 0);
  model.fy_px = K.at<double>(1, 1);
  model.cx_px = K.at<double>(0, 2);
  model.cy_px = K.at<double>(1, 2);
  if (K.at<double>(1, 0) != 0.0 || K.at<double>(2, 0) != 0.0 || K.at<double>(2, 1) != 0.0 ||
      K.at<double>(2, 2) != 1.0) {
    return MakeError(ErrorCode::kParseError, path,
                     "camera_matrix must have the form [fx s cx; 0 fy cy; 0 0 1]");
  }
  // A skew that is round-off of a zero is accepted; a real one is not part of this camera model.
  if (std::abs(K.at<double>(0, 1)) > 1e-9 * std::abs(model.fx_px)) {
    return MakeError(ErrorCode::kUnsupported, path,
                     "camera_matrix has a skew of " + std::to_string(K.at<double>(0, 1)) +
                         " px; only zero skew is supported");
  }

  bool fisheye = false;
  const cv::FileNode model_node = root["distortion_model"];
  if (!model_node.empty() && !model_node.isNone()) {
    if (!model_node.isString()) {
      return MakeError(ErrorCode::kParseError, path, "'distortion_model' must be a string");
    }
    const std::string name = static_cast<std::string>(model_node);
    if (name == "fisheye" || name == "equidistant") {
      fisheye = true;
    } else if (name != "plumb_bob" && name != "radtan" && name != "radial_tangential") {
      return MakeError(ErrorCode::kUnsupported, path,
                       "distortion_model '" + name +
                           "' is not supported (expected plumb_bob, radtan or fisheye)");
    }
  }
  const cv::FileNode fisheye_node = root["fisheye_model"];
  if (!fisheye_node.empty() && fisheye_node.isInt() && static_cast<int>(fisheye_node) != 0) {
    fisheye = true;
  }

  Result<cv::Mat> d = ReadOpenCvMatrix(root, "distortion_coefficients", path);
  if (!d) return d.error();
  if (d->rows != 1 && d->cols != 1) {
    return MakeError(ErrorCode::kParseError, path,
                     "distortion_coefficients must be a row or a column, got " +
                         std::to_string(d->rows) + " x " + std::to_string(d->cols));
  }
  const cv::Mat coefficients = d->reshape(1, 1);
  const int count = coefficients.cols;
  if (fisheye ? count != 4 : (count != 4 && count != 5)) {
    return MakeError(ErrorCode::kParseError, path,
                     "distortion_coefficients has " + std::to_string(count) + " values; " +
                         (fisheye ? std::string("a fisheye model takes 4 (k1 k2 k3 k4)")
                                  : std::string("expected 4 (k1 k2 p1 p2) or 5 (k1 k2 p1 p2 k3)")));
  }
  model.distortion = fisheye ? DistortionModel::kEquidistant : DistortionModel::kRadialTangential;
  model.distortion_coefficients.assign(coefficients.begin<double>(), coefficients.end<double>());
  return Validated(std::move(model), path);
}

// ---- Kalibr camchain YAML, read with yaml-cpp ------------------------------------------------

Result<std::vector<double>> ReadKalibrNumbers(const YAML::Node& camera, const std::string& key,
                                              const std::string& prefix,
                                              const std::filesystem::path& path) {
  const YAML::Node node = camera[key];
  if (!node) return MakeError(ErrorCode::kParseError, path, "missing key '" + prefix + key + "'");
  if (!node.IsSequence()) {
    return MakeError(
        ErrorCode::kParseError, path,
        "'" + prefix + key + "' must be a list, at line " + std::to_string(node.Mark().line + 1));
  }
  std::vector<double> values;
  for (const YAML::Node& element : node) {
    try {
      values.push_back(element.as<double>());
    } catch (const YAML::Exception&) {
      return MakeError(ErrorCode::kParseError, path,
                       "'" + prefix + key + "' holds a non-number at line " +
                           std::to_string(element.Mark().line + 1));
    }
  }
  return values;
}

Result<std::string> ReadKalibrString(const YAML::Node& camera, const std::string& key,
                                     const std::string& prefix, const std::filesystem::path& path) {
  const YAML::Node node = camera[key];
  if (!node) return MakeError(ErrorCode::kParseError, path, "missing key '" + prefix + key + "'");
  if (!node.IsScalar()) {
    return MakeError(ErrorCode::kParseError, path, "'" + prefix + key + "' must be a string");
  }
  return node.Scalar();
}

Result<CameraModel> ParseKalibr(const YAML::Node& camera, const std::string& name,
                                const std::filesystem::path& path) {
  const std::string prefix = name + ".";
  if (!camera.IsMap()) {
    return MakeError(ErrorCode::kParseError, path, "'" + name + "' must be a map");
  }
  Result<std::string> projection = ReadKalibrString(camera, "camera_model", prefix, path);
  if (!projection) return projection.error();
  if (*projection != "pinhole") {
    return MakeError(ErrorCode::kUnsupported, path,
                     prefix + "camera_model '" + *projection + "' is not supported (only pinhole)");
  }
  Result<std::string> distortion_name = ReadKalibrString(camera, "distortion_model", prefix, path);
  if (!distortion_name) return distortion_name.error();

  CameraModel model;
  std::size_t expected_coefficients = 0;
  if (*distortion_name == "radtan") {
    model.distortion = DistortionModel::kRadialTangential;
    expected_coefficients = 4;
  } else if (*distortion_name == "equidistant") {
    model.distortion = DistortionModel::kEquidistant;
    expected_coefficients = 4;
  } else if (*distortion_name == "none") {
    model.distortion = DistortionModel::kNone;
  } else {
    return MakeError(ErrorCode::kUnsupported, path,
                     prefix + "distortion_model '" + *distortion_name +
                         "' is not supported (expected radtan, equidistant or none)");
  }

  Result<std::vector<double>> intrinsics = ReadKalibrNumbers(camera, "intrinsics", prefix, path);
  if (!intrinsics) return intrinsics.error();
  if (intrinsics->size() != 4) {
    return MakeError(ErrorCode::kParseError, path,
                     prefix + "intrinsics: expected 4 values [fu, fv, pu, pv], got " +
                         std::to_string(intrinsics->size()));
  }
  model.fx_px = (*intrinsics)[0];
  model.fy_px = (*intrinsics)[1];
  model.cx_px = (*intrinsics)[2];
  model.cy_px = (*intrinsics)[3];

  if (model.distortion != DistortionModel::kNone || camera["distortion_coeffs"]) {
    Result<std::vector<double>> coefficients =
        ReadKalibrNumbers(camera, "distortion_coeffs", prefix, path);
    if (!coefficients) return coefficients.error();
    if (coefficients->size() != expected_coefficients) {
      return MakeError(ErrorCode::kParseError, path,
                       prefix + "distortion_coeffs: " + *distortion_name + " takes " +
                           std::to_string(expected_coefficients) + " values, got " +
                           std::to_string(coefficients->size()));
    }
    model.distortion_coefficients = std::move(*coefficients);
  }

  Result<std::vector<double>> resolution = ReadKalibrNumbers(camera, "resolution", prefix, path);
  if (!resolution) return resolution.error();
  if (resolution->size() != 2) {
    return MakeError(ErrorCode::kParseError, path,
                     prefix + "resolution: expected 2 values [width, height], got " +
                         std::to_string(resolution->size()));
  }
  for (double v : *resolution) {
    if (v != std::floor(v) || std::abs(v) > 1e6) {
      return MakeError(ErrorCode::kParseError, path,
                       prefix + "resolution: expected integer pixel counts");
    }
  }
  model.width_px = static_cast<int>((*resolution)[0]);
  model.height_px = static_cast<int>((*resolution)[1]);
  return Validated(std::move(model), path);
}

std::string ListKalibrCameras(const YAML::Node& root) {
  std::string names;
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>("");
    if (entry.second.IsMap() && entry.second["intrinsics"]) {
      names += (names.empty() ? "" : ", ") + key;
    }
  }
  return names;
}

}  // namespace

Result<CameraModel> LoadCameraModel(const std::filesystem::path& path,
                                    std::string_view kalibr_camera) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return MakeError(ErrorCode::kNotFound, path, "no such camera calibration file");
  }
  std::ifstream file(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << file.rdbuf();
  if (!file && !file.eof()) {
    return MakeError(ErrorCode::kIoError, path, "cannot read the file");
  }
  const std::string text = buffer.str();

  YAML::Node root;
  try {
    root = YAML::Load(StripOpenCvDirective(text));
  } catch (const YAML::Exception& e) {
    return MakeError(ErrorCode::kParseError, path,
                     "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) {
    return MakeError(ErrorCode::kParseError, path,
                     "expected a YAML map (an OpenCV calibration or a Kalibr camchain)");
  }
  if (root["camera_matrix"] || root["image_width"] || root["distortion_coefficients"]) {
    return ParseOpenCv(text, path);
  }
  const std::string camera_name(kalibr_camera);
  if (const YAML::Node camera = root[camera_name]) return ParseKalibr(camera, camera_name, path);
  const std::string cameras = ListKalibrCameras(root);
  if (!cameras.empty()) {
    return MakeError(
        ErrorCode::kNotFound, path,
        "no camera '" + camera_name + "' in the Kalibr camchain (it has " + cameras + ")");
  }
  return MakeError(ErrorCode::kParseError, path,
                   "neither an OpenCV calibration (no camera_matrix) nor a Kalibr camchain (no '" +
                       camera_name + "')");
}

}  // namespace radcal::camera
