#include "render/scene_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <Eigen/Geometry>

#include "core/error.hpp"
#include "render/image.hpp"

namespace breaksim::render {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

struct Sphere {
  Vec3 c;
  double r;
};

// Bounding sphere of a body in the world (centre of its vertex box).
Sphere body_sphere(const BodyState& b) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : b.shape.vertices) {
    const Vec3 w = b.rotation * v + b.translation;
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  const Vec3 c = 0.5 * (lo + hi);
  double r = 0;
  for (const Vec3& v : b.shape.vertices) r = std::max(r, (b.rotation * v + b.translation - c).norm());
  return {c, r};
}

// Local axis (0..2) and sign of the anvil face that faces `up`.
std::pair<int, double> anvil_top_axis(const AnvilState& a, const Vec3& up) {
  int k = 0;
  double best = -1;
  for (int i = 0; i < 3; ++i) {
    const double d = std::abs(a.rotation.col(i).dot(up));
    if (d > best) best = d, k = i;
  }
  return {k, a.rotation.col(k).dot(up) >= 0 ? 1.0 : -1.0};
}

std::vector<Vec3> anvil_top_corners(const AnvilState& a, const Vec3& up) {
  const auto [k, sign] = anvil_top_axis(a, up);
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  std::vector<Vec3> out;
  for (double si : {-1.0, 1.0})
    for (double sj : {-1.0, 1.0}) {
      Vec3 p = Vec3::Zero();
      p[k] = sign * a.half_extents[k];
      p[i] = si * a.half_extents[i];
      p[j] = sj * a.half_extents[j];
      out.push_back(a.rotation * p + a.translation);
    }
  return out;
}

Eigen::Matrix4d look_at(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized();
  const Vec3 s = f.cross(up).normalized();
  const Vec3 u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d perspective(double fov_y, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(fov_y / 2);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2 * f * n / (n - f);
  m(3, 2) = -1;
  return m;
}

// An up vector not parallel to the viewing direction.
Vec3 usable_up(const Vec3& forward, const Vec3& up) {
  if (forward.cross(up).norm() > 1e-6 * up.norm()) return up.normalized();
  for (const Vec3& alt : {Vec3(Vec3::UnitY()), Vec3(Vec3::UnitX()), Vec3(Vec3::UnitZ())})
    if (forward.cross(alt).norm() > 1e-3) return alt;
  return Vec3::UnitZ();
}

void check_snapshot(const Snapshot& s) {
  if (!std::isfinite(s.time)) throw InputError("snapshot: time is not finite");
  if (!s.up.allFinite() || s.up.norm() == 0) throw InputError("snapshot: up must be finite and non-zero");
  if (s.anvil) {
    const AnvilState& a = *s.anvil;
    if (!(a.half_extents.minCoeff() > 0) || !a.half_extents.allFinite())
      throw InputError("snapshot: anvil half extents must be positive and finite");
    if (!a.rotation.allFinite() || !a.translation.allFinite()) throw InputError("snapshot: anvil pose is not finite");
  }
  for (const BodyState& b : s.bodies) {
    const std::string who = "snapshot: body " + std::to_string(b.id);
    if (!b.rotation.allFinite() || !b.translation.allFinite()) throw InputError(who + ": pose is not finite");
    if (b.shape.vertices.size() < 4 || b.shape.faces.size() < 4)
      throw InputError(who + ": shape needs >= 4 vertices and >= 4 faces");
    for (const Vec3& v : b.shape.vertices)
      if (!v.allFinite()) throw InputError(who + ": a vertex is not finite");
    const int nv = static_cast<int>(b.shape.vertices.size());
    for (const auto& f : b.shape.faces) {
      if (f.size() < 3) throw InputError(who + ": a face has fewer than 3 vertices");
      for (int i : f)
        if (i < 0 || i >= nv) throw InputError(who + ": face index " + std::to_string(i) + " out of range");
    }
  }
}

// Appends the fan triangles of every face of a polyhedron already in world coordinates.
void append_polyhedron(const std::vector<Vec3>& wv, const std::vector<std::vector<int>>& faces, Rgb8 c,
                       std::vector<Vertex>& out) {
  auto f3 = [](const Vec3& v) { return std::array<float, 3>{float(v.x()), float(v.y()), float(v.z())}; };
  const std::array<std::uint8_t, 4> col{c.r, c.g, c.b, 255};
  for (const auto& face : faces) {
    const std::size_t n = face.size();
    Vec3 nrm = Vec3::Zero();  // Newell's method: robust for any planar polygon
    for (std::size_t i = 0; i < n; ++i) nrm += wv[face[i]].cross(wv[face[(i + 1) % n]]);
    if (!(nrm.norm() > 0)) continue;  // degenerate face: nothing to draw
    const auto nn = f3(nrm.normalized());
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const int idx[3] = {face[0], face[i], face[i + 1]};
      // Triangle edge opposite slot k is a real polygon edge, or a fan diagonal to hide.
      const bool real[3] = {true, i + 1 == n - 1, i == 1};
      for (int k = 0; k < 3; ++k) {
        Vertex v;
        v.position = f3(wv[idx[k]]);
        v.normal = nn;
        v.color = col;
        for (int e = 0; e < 3; ++e) v.edge[e] = (e == k || !real[e]) ? 255 : 0;
        v.edge[3] = 0;
        out.push_back(v);
      }
    }
  }
}

struct ColorRange {
  double lo, hi;
};

// Range of a quantity over the bodies (`empty` if there are none), overridden by the settings.
ColorRange color_range(const Snapshot& s, const RenderSettings& st, double (*value)(const BodyState&), ColorRange empty) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const BodyState& b : s.bodies) {
    lo = std::min(lo, value(b));
    hi = std::max(hi, value(b));
  }
  if (s.bodies.empty()) lo = empty.lo, hi = empty.hi;
  if (!std::isnan(st.color_min)) lo = st.color_min;
  if (!std::isnan(st.color_max)) hi = st.color_max;
  return {lo, hi};
}

double size_of(const BodyState& b) { return b.sieve_size; }
double energy_of(const BodyState& b) { return b.absorbed_energy; }
double generation_of(const BodyState& b) { return b.generation; }

double unit_position(double v, ColorRange r, bool log_scale) {
  if (log_scale) v = std::log(v), r.lo = std::log(r.lo), r.hi = std::log(r.hi);
  if (!(r.hi > r.lo)) return 0.5;
  return std::clamp((v - r.lo) / (r.hi - r.lo), 0.0, 1.0);
}

std::int64_t parent_key(const BodyState& b) { return b.parent_id >= 0 ? b.parent_id : b.id; }

constexpr Rgb8 kInk{35, 35, 40};

int overlay_scale(int height) { return std::max(1, static_cast<int>(std::lround(height / 360.0))); }

// Lays out the legend at the top right.
void layout_legend(const Legend& lg, int W, int H, Overlay& o) {
  if (lg.kind == Legend::Kind::None && lg.title.empty()) return;
  const int s = overlay_scale(H), m = 10 * s, th = text_height(s);
  const int right = W - m;
  int y = m;
  if (lg.kind == Legend::Kind::Continuous) {
    const int bw = 12 * s, bh = std::max(20, static_cast<int>(0.4 * H));
    int lw = 0;
    for (std::size_t i = 0; i < lg.entries.size(); ++i) lw = std::max(lw, text_width(lg.entries[i].label, s));
    const int bx = right - lw - 6 * s - bw, by = y + th + 6 * s;
    o.texts.push_back({std::min(bx, right - text_width(lg.title, s)), y, lg.title, kInk, s});
    o.rects.push_back({bx - 1, by - 1, bw + 2, bh + 2, kInk});
    for (int j = 0; j < bh; ++j) o.rects.push_back({bx, by + j, bw, 1, viridis(1.0 - double(j) / (bh - 1))});
    // entries: labels at evenly spaced positions, first = bottom (min), last = top (max)
    const std::size_t n = lg.entries.size();
    for (std::size_t i = 0; i < n; ++i) {
      const int yy = by + bh - 1 - static_cast<int>(std::lround(double(i) / std::max<std::size_t>(1, n - 1) * (bh - 1)));
      o.rects.push_back({bx + bw, yy, 3 * s, std::max(1, s / 2), kInk});
      o.texts.push_back({bx + bw + 6 * s, std::clamp(yy - th / 2, 0, H - th), lg.entries[i].label, kInk, s});
    }
    return;
  }
  int lw = text_width(lg.title, s);
  for (const auto& e : lg.entries) lw = std::max(lw, 7 * s + 4 * s + text_width(e.label, s));
  const int x = right - lw;
  o.texts.push_back({x, y, lg.title, kInk, s});
  y += th + 6 * s;
  for (const auto& e : lg.entries) {
    o.rects.push_back({x - 1, y - 1, 7 * s + 2, 7 * s + 2, kInk});
    o.rects.push_back({x, y, 7 * s, 7 * s, e.color});
    o.texts.push_back({x + 11 * s, y, e.label, kInk, s});
    y += th + 4 * s;
  }
}

}  // namespace

Rgb8 viridis(double t) {
  // matplotlib's viridis sampled at t = 0, 0.1, ..., 1.
  static constexpr unsigned char kTable[11][3] = {{68, 1, 84},    {72, 36, 117},  {65, 68, 135},  {53, 95, 141},
                                                  {42, 120, 142}, {33, 145, 140}, {34, 168, 132}, {68, 191, 112},
                                                  {122, 209, 81}, {189, 223, 38}, {253, 231, 37}};
  if (!(t >= 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  const double x = t * 10;
  const int i = std::min(9, static_cast<int>(x));
  const double f = x - i;
  auto mix = [&](int c) { return static_cast<std::uint8_t>(std::lround(kTable[i][c] + f * (kTable[i + 1][c] - kTable[i][c]))); };
  return {mix(0), mix(1), mix(2)};
}

Rgb8 parent_color(std::int64_t id) {
  // Hue by the golden ratio: consecutive ids get well-separated hues; saturation and value
  // alternate over a 3-cycle so that ids far apart with close hues still differ.
  const std::uint64_t k = static_cast<std::uint64_t>(id);
  const double h = std::fmod(0.07 + static_cast<double>(k % 1000003) * 0.6180339887498949, 1.0) * 6.0;
  const double sat[3] = {0.62, 0.45, 0.75}, val[3] = {0.90, 0.80, 0.70};
  const double S = sat[k % 3], V = val[(k / 3) % 3];
  const int hi = static_cast<int>(h) % 6;
  const double f = h - std::floor(h), p = V * (1 - S), q = V * (1 - S * f), u = V * (1 - S * (1 - f));
  double r = 0, g = 0, b = 0;
  switch (hi) {
    case 0: r = V, g = u, b = p; break;
    case 1: r = q, g = V, b = p; break;
    case 2: r = p, g = V, b = u; break;
    case 3: r = p, g = q, b = V; break;
    case 4: r = u, g = p, b = V; break;
    default: r = V, g = p, b = q; break;
  }
  auto c = [](double x) { return static_cast<std::uint8_t>(std::lround(255 * x)); };
  return {c(r), c(g), c(b)};
}

std::string format_time(double t) {
  if (std::abs(t) < 1.0) return "t = " + fmt("%.2f", t * 1e3) + " ms";
  return "t = " + fmt("%.3f", t) + " s";
}

std::string format_length(double L) {
  if (L >= 1.0) return fmt("%g", L) + " m";
  if (L >= 1e-3) return fmt("%g", L * 1e3) + " mm";
  return fmt("%g", L * 1e6) + " um";
}

double nice_length_below(double L) {
  const double p = std::pow(10.0, std::floor(std::log10(L) + 1e-12));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= L * (1 + 1e-12)) return m * p;
  return p;
}

Camera make_camera(const Snapshot& snap, const RenderSettings& st) {
  Camera cam;
  cam.fov_y = st.fov_y;
  cam.aspect = double(st.width) / st.height;
  const Vec3 up = snap.up.normalized();
  std::vector<Sphere> spheres;
  for (const BodyState& b : snap.bodies) spheres.push_back(body_sphere(b));
  if (snap.anvil && (st.frame_anvil || spheres.empty()))
    for (const Vec3& p : anvil_top_corners(*snap.anvil, up)) spheres.push_back({p, 0.0});
  if (spheres.empty()) spheres.push_back({Vec3::Zero(), 0.01});

  if (st.camera_mode == CameraMode::Explicit) {
    cam.position = st.camera_position;
    cam.target = st.camera_target;
    cam.up = usable_up(cam.target - cam.position, up);
  } else {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Sphere& s : spheres) {
      lo = lo.cwiseMin(s.c - Vec3::Constant(s.r));
      hi = hi.cwiseMax(s.c + Vec3::Constant(s.r));
    }
    const Vec3 target = 0.5 * (lo + hi);
    Vec3 e1 = Vec3::UnitX() - Vec3::UnitX().dot(up) * up;
    if (e1.norm() < 1e-3) e1 = Vec3::UnitY() - Vec3::UnitY().dot(up) * up;
    e1.normalize();
    const Vec3 e2 = up.cross(e1);
    const double az = st.auto_azimuth, el = st.auto_elevation;
    const Vec3 d = std::cos(el) * (std::cos(az) * e1 + std::sin(az) * e2) + std::sin(el) * up;
    const Vec3 f = -d, s = f.cross(up).normalized(), v = s.cross(f);
    // Fit into a slightly smaller frustum, leaving room for the legend and annotations.
    const double ta = 0.86 * std::tan(st.fov_y / 2), tb = 0.80 * cam.aspect * std::tan(st.fov_y / 2);
    const double a = std::atan(ta), b = std::atan(tb);
    double D = 0;
    for (const Sphere& sp : spheres) {
      const Vec3 rel = sp.c - target;
      const double x = rel.dot(s), y = rel.dot(v), z = rel.dot(f);
      D = std::max(D, (std::abs(y) * std::cos(a) + sp.r) / std::sin(a) - z);
      D = std::max(D, (std::abs(x) * std::cos(b) + sp.r) / std::sin(b) - z);
      D = std::max(D, sp.r - z);
    }
    if (!(D > 0)) D = 0.1;
    cam.target = target;
    cam.position = target + D * d;
    cam.up = up;
  }
  // Clipping planes from the depth range of the scene.
  const Vec3 f = (cam.target - cam.position).normalized();
  double dmin = std::numeric_limits<double>::infinity(), dmax = 0;
  for (const Sphere& sp : spheres) {
    const double z = (sp.c - cam.position).dot(f);
    dmin = std::min(dmin, z - sp.r);
    dmax = std::max(dmax, z + sp.r);
  }
  const double dist = (cam.target - cam.position).norm();
  cam.far_plane = std::max(1.25 * dmax, 2.0 * dist);
  cam.near_plane = std::max(cam.far_plane * 1e-4, dmin > 0 ? 0.8 * dmin : cam.far_plane * 1e-4);
  cam.view = look_at(cam.position, cam.target, cam.up);
  cam.projection = perspective(cam.fov_y, cam.aspect, cam.near_plane, cam.far_plane);
  return cam;
}

RenderScene build_scene(const Snapshot& snap, const RenderSettings& st) {
  RenderScene sc;
  build_scene(snap, st, sc);
  return sc;
}

void build_scene(const Snapshot& snap, const RenderSettings& st, RenderScene& sc) {
  validate(st);
  check_snapshot(snap);
  sc.vertices.clear();
  sc.meshes.clear();
  sc.legend = Legend{};
  sc.annotations.clear();
  sc.overlay = Overlay{};
  sc.scale_bar_length = 0;
  sc.width = st.width;
  sc.height = st.height;
  sc.supersample = st.supersample;
  sc.background = st.background;
  sc.edge_width = st.edge_width;
  sc.edge_darkening = st.edge_darkening;
  sc.camera = make_camera(snap, st);
  sc.light.ambient = st.ambient;
  sc.light.direction_view = st.light_direction.normalized();
  sc.light.direction_world = sc.camera.view.block<3, 3>(0, 0).transpose() * sc.light.direction_view;

  // Colours and legend.
  std::vector<Rgb8> colors(snap.bodies.size());
  Legend& lg = sc.legend;
  switch (st.color_mode) {
    case ColorMode::Parent: {
      std::map<std::int64_t, int> keys;
      for (std::size_t i = 0; i < snap.bodies.size(); ++i) {
        colors[i] = parent_color(parent_key(snap.bodies[i]));
        keys[parent_key(snap.bodies[i])]++;
      }
      lg.kind = Legend::Kind::Discrete;
      lg.title = "parent particle";
      if (keys.size() <= 8) {
        for (const auto& [k, n] : keys) lg.entries.push_back({"#" + std::to_string(k), parent_color(k)});
      } else {
        lg.title += " (" + std::to_string(keys.size()) + ")";
      }
      break;
    }
    case ColorMode::Generation: {
      const ColorRange r = color_range(snap, st, generation_of, {0, 1});
      const int g0 = static_cast<int>(std::floor(r.lo)), g1 = static_cast<int>(std::ceil(r.hi));
      for (std::size_t i = 0; i < snap.bodies.size(); ++i)
        colors[i] = viridis(unit_position(snap.bodies[i].generation, {double(g0), double(g1)}, false));
      lg.kind = Legend::Kind::Discrete;
      lg.title = "generation";
      for (int g = g0; g <= g1 && lg.entries.size() < 10; ++g)
        lg.entries.push_back({std::to_string(g), viridis(unit_position(g, {double(g0), double(g1)}, false))});
      break;
    }
    case ColorMode::Size: {
      for (const BodyState& b : snap.bodies)
        if (!(b.sieve_size > 0) || !std::isfinite(b.sieve_size))
          throw InputError("snapshot: body " + std::to_string(b.id) + ": sieve_size must be positive to colour by size");
      const ColorRange r = color_range(snap, st, size_of, {1e-3, 1e-2});
      if (!(r.lo > 0)) throw InputError("render settings: color_min must be positive for colour by size (log scale)");
      for (std::size_t i = 0; i < snap.bodies.size(); ++i) colors[i] = viridis(unit_position(snap.bodies[i].sieve_size, r, true));
      lg.kind = Legend::Kind::Continuous;
      lg.title = "sieve size (mm)";
      lg.unit = "m";
      lg.min = r.lo, lg.max = r.hi;
      for (int i = 0; i < 3; ++i) {  // log scale: min, geometric mean, max
        const double v = r.lo * std::pow(r.hi / r.lo, i / 2.0);
        lg.entries.push_back({fmt("%.3g", v * 1e3), viridis(i / 2.0)});
      }
      break;
    }
    case ColorMode::Energy: {
      for (const BodyState& b : snap.bodies)
        if (!std::isfinite(b.absorbed_energy))
          throw InputError("snapshot: body " + std::to_string(b.id) + ": absorbed_energy is not finite");
      const ColorRange r = color_range(snap, st, energy_of, {0, 1000});
      for (std::size_t i = 0; i < snap.bodies.size(); ++i)
        colors[i] = viridis(unit_position(snap.bodies[i].absorbed_energy, r, false));
      lg.kind = Legend::Kind::Continuous;
      lg.title = "energy (J/kg)";
      lg.unit = "J/kg";
      lg.min = r.lo, lg.max = r.hi;
      for (int i = 0; i < 3; ++i) lg.entries.push_back({fmt("%.4g", r.lo + (r.hi - r.lo) * i / 2.0), viridis(i / 2.0)});
      break;
    }
  }

  // Meshes: bodies in snapshot order, then the anvil, all in one vertex buffer.
  std::size_t total = 36;
  for (const BodyState& b : snap.bodies)
    for (const auto& f : b.shape.faces) total += 3 * (f.size() - 2);
  sc.vertices.reserve(total);
  sc.meshes.reserve(snap.bodies.size() + 1);
  std::vector<Vec3> wv;
  for (std::size_t i = 0; i < snap.bodies.size(); ++i) {
    const BodyState& b = snap.bodies[i];
    wv.clear();
    for (const Vec3& v : b.shape.vertices) wv.push_back(b.rotation * v + b.translation);
    Mesh m;
    m.kind = Mesh::Kind::Body;
    m.body_id = b.id;
    m.first_vertex = sc.vertices.size();
    append_polyhedron(wv, b.shape.faces, colors[i], sc.vertices);
    m.vertex_count = sc.vertices.size() - m.first_vertex;
    sc.meshes.push_back(m);
  }
  if (snap.anvil) {
    const ConvexPolyhedron box = make_box(snap.anvil->half_extents);
    wv.clear();
    for (const Vec3& v : box.vertices) wv.push_back(snap.anvil->rotation * v + snap.anvil->translation);
    Mesh m;
    m.kind = Mesh::Kind::Anvil;
    m.first_vertex = sc.vertices.size();
    append_polyhedron(wv, box.faces, kAnvilColor, sc.vertices);
    m.vertex_count = sc.vertices.size() - m.first_vertex;
    sc.meshes.push_back(m);
  }

  // Annotations and scale bar (top left, bottom left).
  const int s = overlay_scale(st.height), margin = 10 * s, th = text_height(s);
  if (st.annotations) {
    sc.annotations.push_back(format_time(snap.time));
    sc.annotations.push_back("bodies: " + std::to_string(snap.bodies.size()));
    if (snap.fines_count > 0 || snap.fines_mass > 0) {
      const double g = snap.fines_mass * 1e3;
      sc.annotations.push_back("fines: " + std::to_string(snap.fines_count) + " (" +
                               (g >= 1 || g == 0 ? fmt("%.3g", g) + " g)" : fmt("%.3g", g * 1e3) + " mg)"));
    }
    int y = margin;
    for (const std::string& line : sc.annotations) {
      sc.overlay.texts.push_back({margin, y, line, kInk, s});
      y += th + 4 * s;
    }
    const double dist = (sc.camera.target - sc.camera.position).norm();
    const double px_per_m = st.height / (2 * dist * std::tan(st.fov_y / 2));
    const double L = nice_length_below(0.15 * st.width / px_per_m);
    const int len = static_cast<int>(std::lround(L * px_per_m));
    if (len >= 4) {
      sc.scale_bar_length = L;
      const int by = st.height - margin - 3 * s;
      sc.overlay.rects.push_back({margin, by, len, 3 * s, kInk});
      sc.overlay.rects.push_back({margin, by - 3 * s, std::max(1, s), 6 * s, kInk});
      sc.overlay.rects.push_back({margin + len - std::max(1, s), by - 3 * s, std::max(1, s), 6 * s, kInk});
      const std::string label = format_length(L);
      sc.overlay.texts.push_back({margin + std::max(0, (len - text_width(label, s)) / 2), by - 6 * s - th, label, kInk, s});
    }
  }
  if (st.legend) layout_legend(sc.legend, st.width, st.height, sc.overlay);
}

}  // namespace breaksim::render
