#include "render/settings.hpp"

#include <cmath>

#include "core/error.hpp"

namespace breaksim::render {

ColorMode parse_color_mode(const std::string& name) {
  if (name == "parent") return ColorMode::Parent;
  if (name == "generation") return ColorMode::Generation;
  if (name == "size") return ColorMode::Size;
  if (name == "energy") return ColorMode::Energy;
  throw InputError("colour mode '" + name + "': expected parent, generation, size or energy");
}

std::string to_string(ColorMode mode) {
  switch (mode) {
    case ColorMode::Parent: return "parent";
    case ColorMode::Generation: return "generation";
    case ColorMode::Size: return "size";
    case ColorMode::Energy: return "energy";
  }
  return "?";
}

namespace {
bool finite(const Vec3& v) { return v.allFinite(); }
}  // namespace

void validate(const RenderSettings& s) {
  auto bad = [](const std::string& what) { throw InputError("render settings: " + what); };
  if (s.width < 16 || s.width > 8192) bad("width " + std::to_string(s.width) + " px is outside 16..8192");
  if (s.height < 16 || s.height > 8192) bad("height " + std::to_string(s.height) + " px is outside 16..8192");
  if (!(s.fov_y > 0 && s.fov_y < M_PI)) bad("fov_y must be in (0, pi) rad");
  if (!std::isfinite(s.auto_azimuth)) bad("auto_azimuth must be finite");
  if (!(std::abs(s.auto_elevation) < M_PI / 2)) bad("auto_elevation must be in (-pi/2, pi/2) rad");
  if (s.camera_mode == CameraMode::Explicit) {
    if (!finite(s.camera_position) || !finite(s.camera_target)) bad("camera position and target must be finite");
    if ((s.camera_position - s.camera_target).norm() <= 0) bad("camera position equals camera target");
  }
  if (!finite(s.light_direction) || s.light_direction.norm() == 0) bad("light_direction must be finite and non-zero");
  if (!(s.ambient >= 0 && s.ambient <= 1)) bad("ambient must be in [0, 1]");
  if (!(s.edge_width >= 0 && s.edge_width <= 16)) bad("edge_width must be in [0, 16] px");
  if (s.supersample < 1 || s.supersample > 4) bad("supersample must be 1..4");
  if (static_cast<long>(s.width) * s.supersample > 8192 || static_cast<long>(s.height) * s.supersample > 8192)
    bad("width and height times supersample must not exceed 8192 px");
  if (!(s.edge_darkening >= 0 && s.edge_darkening <= 1)) bad("edge_darkening must be in [0, 1]");
  const bool has_min = !std::isnan(s.color_min), has_max = !std::isnan(s.color_max);
  if ((has_min && !std::isfinite(s.color_min)) || (has_max && !std::isfinite(s.color_max)))
    bad("color_min / color_max must be finite or NaN");
  if (has_min && has_max && !(s.color_max > s.color_min)) bad("color_max must exceed color_min");
}

}  // namespace breaksim::render
