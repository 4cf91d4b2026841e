#pragma once
/// \file Settings of the renderer; every field has its default and its unit.
#include <cstdint>
#include <limits>
#include <string>

#include "core/geometry.hpp"

namespace breaksim::render {

/// An 8-bit sRGB colour.
struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

/// What the body colour shows.
enum class ColorMode {
  Parent,      ///< one colour per parent particle (stable palette keyed on the id); no colour bar
  Generation,  ///< breakage generation (0, 1, 2, ...): discrete viridis legend
  Size,        ///< sieve size (m, labelled in mm): viridis colour bar
  Energy,      ///< absorbed specific energy (J/kg): viridis colour bar
};

/// How the camera is placed.
enum class CameraMode {
  Auto,      ///< frames every body and the anvil's top face from an elevated 3/4 view
  Explicit,  ///< camera_position, camera_target and fov_y as given
};

/// Parses "parent", "generation", "size" or "energy"; throws InputError otherwise.
ColorMode parse_color_mode(const std::string& name);
/// Name of a colour mode, as accepted by parse_color_mode.
std::string to_string(ColorMode mode);

/// Everything that controls how a snapshot becomes an image.
struct RenderSettings {
  int width = 1280;  ///< image width (unit: px), 16..8192
  int height = 720;  ///< image height (unit: px), 16..8192

  ColorMode color_mode = ColorMode::Parent;  ///< default: by parent particle
  /// Range of the quantitative colour modes, in the mode's SI unit (m for Size, J/kg for Energy).
  /// NaN (default) = the snapshot's own minimum / maximum. Fix both for a video, so that a colour
  /// means the same value in every frame.
  double color_min = std::numeric_limits<double>::quiet_NaN();
  double color_max = std::numeric_limits<double>::quiet_NaN();

  CameraMode camera_mode = CameraMode::Auto;    ///< default: automatic framing
  Vec3 camera_position = Vec3(0.1, -0.1, 0.1);  ///< Explicit mode: eye position (unit: m)
  Vec3 camera_target = Vec3::Zero();            ///< Explicit mode: point looked at (unit: m)
  double fov_y = 0.6981317007977318;            ///< vertical field of view, both modes (unit: rad; default 40 deg), in (0, pi)
  double auto_azimuth =
      0.6108652381980153;  ///< Auto mode: azimuth of the eye about `up`, from the world x axis (unit: rad; default 35 deg)
  double auto_elevation =
      0.4363323129985824;  ///< Auto mode: elevation of the eye above the horizontal (unit: rad; default 25 deg), in (-pi/2, pi/2)
  bool frame_anvil = true;  ///< Auto mode: keep the anvil's whole top face in view

  Rgb8 background = {242, 244, 247};  ///< background colour (8-bit sRGB)
  /// Direction towards the light, in the camera frame (x right, y up, z towards the viewer);
  /// normalised internally (dimensionless, non-zero). Default: from the upper left, in front.
  Vec3 light_direction = Vec3(-0.4, 0.6, 0.7);
  double ambient = 0.3;          ///< ambient fraction of the lighting (dimensionless, 0..1)
  double edge_width = 1.5;       ///< width of the dark polygon edges (unit: px; 0 = no edges), 0..16
  double edge_darkening = 0.45;  ///< edge colour = face colour * (1 - edge_darkening) (dimensionless, 0..1)

  /// Supersampling: draw at supersample x the resolution and average supersample^2 pixels per
  /// output pixel, smoothing silhouettes (dimensionless, 1..4; the drawing cost grows as its square).
  int supersample = 1;

  bool annotations = true;  ///< time, body and fines counts (top left) and a scale bar (bottom left)
  bool legend = true;       ///< legend or colour bar (top right)
};

/// Throws InputError naming the first invalid field.
void validate(const RenderSettings& s);

}  // namespace breaksim::render
