#include "report/plot.hpp"

#include <plplot.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>
#include <fcntl.h>
#include <unistd.h>

#include "core/error.hpp"

namespace breaksim::report {
namespace {
namespace fs = std::filesystem;

constexpr const char* kDriver = "pngcairo";
constexpr int kPaletteSize = 10;
// cmap0 layout: 0 background, 1 axes and text, 2 grid, 3.. the series palette.
constexpr int kBackground = 0, kForeground = 1, kGrid = 2, kFirstSeriesColour = 3;
// Colour-blind-friendly categorical palette (the "tab10" colours).
constexpr std::array<std::array<PLINT, 3>, kPaletteSize> kPalette = {{
    {31, 119, 180},
    {255, 127, 14},
    {44, 160, 44},
    {214, 39, 40},
    {148, 103, 189},
    {140, 86, 75},
    {227, 119, 194},
    {127, 127, 127},
    {188, 189, 34},
    {23, 190, 207},
}};
// Marker: an open circle (Hershey glyph, drawn as Unicode by the cairo driver); error bars
// stay visible through it.
constexpr const char* kMarker = "#(840)";

std::mutex& plplot_mutex() {
  static std::mutex m;
  return m;
}

// Built with append(): GCC 12 warns falsely (-Wrestrict) on short literal + string chains.
std::string chart_name(const Chart& c, size_t index, size_t count) {
  std::string name = "chart";
  if (count > 1) name.append(" ").append(std::to_string(index + 1));
  if (!c.title.empty()) name.append(" \"").append(c.title).append("\"");
  return name;
}

std::string series_name(const Series& s, size_t index) {
  std::string name = "series ";
  name.append(std::to_string(index + 1));
  if (!s.label.empty()) name.append(" \"").append(s.label).append("\"");
  return name;
}

void check_values(const std::vector<double>& v, bool log_axis, const std::string& what, const std::string& where) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw InputError(where + ": " + what + "[" + std::to_string(i) + "] is not a finite number");
    }
    if (log_axis && !(v[i] > 0.0)) {
      std::ostringstream value;
      value << v[i];
      throw InputError(where + ": " + what + "[" + std::to_string(i) + "] = " + value.str() +
                       " is not positive, but the axis is logarithmic");
    }
  }
}

void check_range(const std::optional<AxisRange>& r, bool log_axis, const std::string& axis, const std::string& where) {
  if (!r) return;
  if (!std::isfinite(r->min) || !std::isfinite(r->max) || !(r->min < r->max)) {
    throw InputError(where + ": " + axis + " range must be finite with min < max");
  }
  if (log_axis && !(r->min > 0.0)) {
    throw InputError(where + ": " + axis + " range must be positive on a logarithmic axis");
  }
}

void validate(const Chart& c, const std::string& where) {
  if (c.series.empty()) throw InputError(where + ": the chart has no series");
  check_range(c.x_range, c.log_x, "x", where);
  check_range(c.y_range, c.log_y, "y", where);
  for (size_t k = 0; k < c.series.size(); ++k) {
    const Series& s = c.series[k];
    const std::string w = where + ", " + series_name(s, k);
    if (s.x.empty()) throw InputError(w + ": the series has no points");
    if (s.x.size() != s.y.size()) {
      throw InputError(w + ": " + std::to_string(s.x.size()) + " x values but " + std::to_string(s.y.size()) + " y values");
    }
    const bool bars = !s.y_low.empty() || !s.y_high.empty();
    if (bars && (s.y_low.size() != s.y.size() || s.y_high.size() != s.y.size())) {
      throw InputError(w + ": error bars need y_low and y_high of the length of y (" + std::to_string(s.y.size()) + "), got " +
                       std::to_string(s.y_low.size()) + " and " + std::to_string(s.y_high.size()));
    }
    if (s.style != Series::Line && s.style != Series::Points && s.style != Series::LinePoints) {
      throw InputError(w + ": unknown style");
    }
    check_values(s.x, c.log_x, "x", w);
    check_values(s.y, c.log_y, "y", w);
    check_values(s.y_low, c.log_y, "y_low", w);
    check_values(s.y_high, c.log_y, "y_high", w);
    for (size_t i = 0; i < s.y_low.size(); ++i) {
      if (s.y_low[i] > s.y_high[i]) {
        throw InputError(w + ": y_low[" + std::to_string(i) + "] > y_high[" + std::to_string(i) + "]");
      }
    }
  }
}

// Axis limits in plot coordinates (log10 of the data on a log axis).
std::pair<double, double> axis_limits(const std::optional<AxisRange>& r, bool log_axis, double lo, double hi) {
  if (r) {
    if (log_axis) return {std::log10(r->min), std::log10(r->max)};
    return {r->min, r->max};
  }
  if (log_axis) {
    // Padded by 5 % of the span in decades; widened to whole decades if no decade would be
    // inside (PLplot labels a log axis at decades only).
    const double a = std::log10(lo), b = std::log10(hi);
    const double pad = b > a ? 0.05 * (b - a) : 0.1;
    double a1 = a - pad, b1 = b + pad;
    if (std::floor(b1) < std::ceil(a1)) a1 = std::floor(a1), b1 = std::ceil(b1);
    return {a1, b1};
  }
  if (hi <= lo) {
    const double d = std::max(std::abs(lo) * 0.1, 1.0);
    return {lo - d, hi + d};
  }
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}

std::vector<PLFLT> to_plot(const std::vector<double>& v, bool log_axis) {
  std::vector<PLFLT> out(v.begin(), v.end());
  if (log_axis) {
    for (auto& e : out) e = std::log10(e);
  }
  return out;
}

PLINT colour_of(const Series& s, size_t index) {
  const long i = s.colour_index >= 0 ? s.colour_index : static_cast<long>(index);
  return kFirstSeriesColour + static_cast<PLINT>(i % kPaletteSize);
}

bool has_line(const Series& s) { return s.style == Series::Line || s.style == Series::LinePoints; }
bool has_points(const Series& s) { return s.style == Series::Points || s.style == Series::LinePoints; }

void draw_legend(const Chart& c) {
  if (c.legend == LegendPosition::None) return;
  std::vector<size_t> entries;
  for (size_t k = 0; k < c.series.size(); ++k) {
    if (!c.series[k].label.empty()) entries.push_back(k);
  }
  if (entries.empty()) return;
  const PLINT n = static_cast<PLINT>(entries.size());
  std::vector<PLINT> opt(n), text_colours(n, kForeground), colours(n), styles(n), symbol_numbers(n);
  std::vector<PLINT> box_colours(n, 0), box_patterns(n, 0);
  std::vector<PLFLT> widths(n, 2.0), symbol_scales(n, 1.0), box_scales(n, 1.0), box_widths(n, 1.0);
  std::vector<const char*> text(n), symbols(n, kMarker);
  for (PLINT i = 0; i < n; ++i) {
    const Series& s = c.series[entries[i]];
    opt[i] = (has_line(s) ? PL_LEGEND_LINE : 0) | (has_points(s) ? PL_LEGEND_SYMBOL : 0);
    text[i] = s.label.c_str();
    colours[i] = colour_of(s, entries[i]);
    styles[i] = s.dashed ? 2 : 1;
    symbol_numbers[i] = has_line(s) ? 2 : 1;
  }
  PLINT position = PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
  switch (c.legend) {
    case LegendPosition::TopLeft: position |= PL_POSITION_TOP | PL_POSITION_LEFT; break;
    case LegendPosition::TopRight: position |= PL_POSITION_TOP | PL_POSITION_RIGHT; break;
    case LegendPosition::BottomLeft: position |= PL_POSITION_BOTTOM | PL_POSITION_LEFT; break;
    case LegendPosition::BottomRight: position |= PL_POSITION_BOTTOM | PL_POSITION_RIGHT; break;
    case LegendPosition::None: return;
  }
  PLFLT w = 0, h = 0;
  pllsty(1);
  plwidth(1.0);
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, position, 0.02, 0.03, 0.08, kBackground, kForeground, 1, 0, 0,
           n, opt.data(), 1.0, 0.9, 2.0, 0.0, text_colours.data(), text.data(), box_colours.data(), box_patterns.data(),
           box_scales.data(), box_widths.data(), colours.data(), styles.data(), widths.data(), colours.data(),
           symbol_scales.data(), symbol_numbers.data(), symbols.data());
}

// Draws one validated chart into subpage `page` (1-based).
void draw_chart(const Chart& c, PLINT page) {
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const Series& s : c.series) {
    for (double v : s.x) xlo = std::min(xlo, v), xhi = std::max(xhi, v);
    for (double v : s.y) ylo = std::min(ylo, v), yhi = std::max(yhi, v);
    for (double v : s.y_low) ylo = std::min(ylo, v);
    for (double v : s.y_high) yhi = std::max(yhi, v);
  }
  const auto [x0, x1] = axis_limits(c.x_range, c.log_x, xlo, xhi);
  const auto [y0, y1] = axis_limits(c.y_range, c.log_y, ylo, yhi);

  pladv(page);
  plvsta();
  plwind(x0, x1, y0, y1);
  const std::string xopt = std::string("bcnst") + (c.log_x ? "l" : "");
  const std::string yopt = std::string("bcnstv") + (c.log_y ? "l" : "");
  // Grid first, so that data and axes are drawn over it.
  plcol0(kGrid);
  plwidth(1.0);
  pllsty(1);
  plbox(c.log_x ? "gl" : "g", 0.0, 0, c.log_y ? "gl" : "g", 0.0, 0);

  for (size_t k = 0; k < c.series.size(); ++k) {
    const Series& s = c.series[k];
    const auto x = to_plot(s.x, c.log_x);
    const auto y = to_plot(s.y, c.log_y);
    const PLINT n = static_cast<PLINT>(x.size());
    plcol0(colour_of(s, k));
    if (!s.y_low.empty()) {
      const auto lo = to_plot(s.y_low, c.log_y);
      const auto hi = to_plot(s.y_high, c.log_y);
      pllsty(1);
      plwidth(1.5);
      plerry(n, x.data(), lo.data(), hi.data());
    }
    if (has_line(s) && n >= 2) {
      pllsty(s.dashed ? 2 : 1);
      plwidth(2.0);
      plline(n, x.data(), y.data());
    }
    if (has_points(s)) {
      pllsty(1);
      plwidth(1.0);
      plstring(n, x.data(), y.data(), kMarker);
    }
  }

  plcol0(kForeground);
  pllsty(1);
  plwidth(1.0);
  plbox(xopt.c_str(), 0.0, 0, yopt.c_str(), 0.0, 0);
  pllab(c.x_label.c_str(), c.y_label.c_str(), c.title.c_str());
  draw_legend(c);
}

bool driver_available() {
  // plgDevs fills caller-provided arrays; ask for a generous number of entries.
  constexpr int kMax = 128;
  std::array<const char*, kMax> menu{}, names{};
  const char** pmenu = menu.data();
  const char** pnames = names.data();
  int n = kMax;
  plgDevs(&pmenu, &pnames, &n);
  for (int i = 0; i < n && i < kMax; ++i) {
    if (pnames[i] && std::strcmp(pnames[i], kDriver) == 0) return true;
  }
  return false;
}

bool looks_like_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::array<unsigned char, 8> sig{};
  in.read(reinterpret_cast<char*>(sig.data()), sig.size());
  static constexpr std::array<unsigned char, 8> kSig = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!in || sig != kSig) return false;
  std::error_code ec;
  return fs::file_size(p, ec) > 8 + 25 + 12 && !ec;  // signature, IHDR and IEND chunks at least
}

// Ends the PLplot stream made for one call and restores the caller's current stream.
class StreamGuard {
public:
  StreamGuard() {
    plgstrm(&previous_);
    plmkstrm(&stream_);
    if (stream_ < 0) throw EnvironmentError("PLplot: cannot create a new plot stream");
  }
  ~StreamGuard() { end(); }
  void end() {
    if (stream_ < 0) return;
    plsstrm(stream_);
    plend1();
    plsstrm(previous_);
    stream_ = -1;
  }
  StreamGuard(const StreamGuard&) = delete;
  StreamGuard& operator=(const StreamGuard&) = delete;

private:
  PLINT previous_ = 0, stream_ = -1;
};

// Removes a temporary file unless released.
class TempFile {
public:
  explicit TempFile(fs::path p) : path_(std::move(p)) {}
  ~TempFile() {
    if (!path_.empty()) {
      std::error_code ec;
      fs::remove(path_, ec);
    }
  }
  const fs::path& path() const { return path_; }
  void release() { path_.clear(); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

private:
  fs::path path_;
};

void render(const std::vector<Chart>& charts, int rows, int cols, const std::string& path, int width_px, int height_px) {
  if (path.empty()) throw InputError("plot: empty output path");
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    throw InputError(path + ": image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                     " px is outside 16..8192 px");
  }
  if (rows < 1 || cols < 1) throw InputError(path + ": a grid needs at least one row and one column");
  if (charts.empty()) throw InputError(path + ": no chart to draw");
  if (charts.size() > static_cast<size_t>(rows) * static_cast<size_t>(cols)) {
    throw InputError(path + ": " + std::to_string(charts.size()) + " charts do not fit a " + std::to_string(rows) + "x" +
                     std::to_string(cols) + " grid");
  }
  for (size_t i = 0; i < charts.size(); ++i) validate(charts[i], path + ": " + chart_name(charts[i], i, charts.size()));

  const fs::path target(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw InputError(path + ": is a folder");
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec)) throw InputError(path + ": folder " + folder.string() + " does not exist");

  std::lock_guard<std::mutex> lock(plplot_mutex());
  if (!driver_available()) {
    throw EnvironmentError(path + ": the PLplot driver \"" + kDriver +
                           "\" is not installed (apt-get install plplot-driver-cairo, or run scripts/setup.sh)");
  }

  static std::atomic<unsigned long> counter{0};
  std::string tmp_name = ".";
  tmp_name.append(target.filename().string()).append(".tmp-").append(std::to_string(::getpid()));
  tmp_name.append("-").append(std::to_string(counter++));
  TempFile tmp(folder / tmp_name);
  // Create the temporary file here: PLplot would prompt on stdin and exit on a file it cannot open.
  const int fd = ::open(tmp.path().c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    const std::string why = std::strerror(errno);
    tmp.release();
    throw InputError(path + ": cannot write (" + why + ")");
  }
  ::close(fd);

  {
    StreamGuard stream;
    plsdev(kDriver);
    plsfnam(tmp.path().c_str());
    plspage(0.0, 0.0, width_px, height_px, 0, 0);
    std::array<PLINT, kFirstSeriesColour + kPaletteSize> r{}, g{}, b{};
    r[kBackground] = g[kBackground] = b[kBackground] = 255;
    r[kForeground] = g[kForeground] = b[kForeground] = 0;
    r[kGrid] = g[kGrid] = b[kGrid] = 225;
    for (int i = 0; i < kPaletteSize; ++i) {
      r[kFirstSeriesColour + i] = kPalette[i][0];
      g[kFirstSeriesColour + i] = kPalette[i][1];
      b[kFirstSeriesColour + i] = kPalette[i][2];
    }
    plscmap0(r.data(), g.data(), b.data(), static_cast<PLINT>(r.size()));
    plssub(cols, rows);
    plinit();
    for (size_t i = 0; i < charts.size(); ++i) draw_chart(charts[i], static_cast<PLINT>(i + 1));
    stream.end();  // writes and closes the file
  }

  if (!looks_like_png(tmp.path())) throw EnvironmentError(path + ": PLplot did not write a complete PNG (disk full?)");
  fs::rename(tmp.path(), target, ec);
  if (ec) throw InputError(path + ": cannot rename into place (" + ec.message() + ")");
  tmp.release();
}

}  // namespace

void write_png(const Chart& chart, const std::string& path, int width_px, int height_px) {
  render({chart}, 1, 1, path, width_px, height_px);
}

void write_png_grid(const std::vector<Chart>& charts, int rows, int cols, const std::string& path, int width_px, int height_px) {
  render(charts, rows, cols, path, width_px, height_px);
}

std::vector<std::size_t> pareto_front(const std::vector<double>& cost, const std::vector<double>& error) {
  if (cost.size() != error.size()) {
    throw InputError("pareto_front: " + std::to_string(cost.size()) + " costs but " + std::to_string(error.size()) + " errors");
  }
  for (size_t i = 0; i < cost.size(); ++i) {
    if (!std::isfinite(cost[i]) || !std::isfinite(error[i])) {
      throw InputError("pareto_front: point " + std::to_string(i) + " has a cost or error that is not a finite number");
    }
  }
  std::vector<size_t> order(cost.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (cost[a] != cost[b]) return cost[a] < cost[b];
    if (error[a] != error[b]) return error[a] < error[b];
    return a < b;
  });
  // In this order, a point is dominated exactly when an earlier point that is not identical to
  // it has an error <= its error; identical points are adjacent, so compare with the best error
  // before its group of identical points.
  std::vector<size_t> front;
  double best_before_group = std::numeric_limits<double>::infinity();
  double best = best_before_group;
  for (size_t k = 0; k < order.size(); ++k) {
    const size_t i = order[k];
    const bool new_group = k == 0 || cost[i] != cost[order[k - 1]] || error[i] != error[order[k - 1]];
    if (new_group) best_before_group = best;
    if (error[i] < best_before_group) front.push_back(i);
    best = std::min(best, error[i]);
  }
  return front;
}

std::vector<std::size_t> pareto_front_beyond_noise(const std::vector<double>& cost, const std::vector<double>& cost_lo,
                                                   const std::vector<double>& cost_hi, const std::vector<double>& error,
                                                   double error_noise) {
  const size_t n = cost.size();
  if (cost_lo.size() != n || cost_hi.size() != n || error.size() != n) {
    throw InputError("pareto_front_beyond_noise: " + std::to_string(n) + " costs, " + std::to_string(cost_lo.size()) +
                     " lower and " + std::to_string(cost_hi.size()) + " upper costs, " + std::to_string(error.size()) +
                     " errors");
  }
  if (!std::isfinite(error_noise) || error_noise < 0) {
    throw InputError("pareto_front_beyond_noise: the error noise must be a finite number >= 0");
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(cost[i]) || !std::isfinite(cost_lo[i]) || !std::isfinite(cost_hi[i]) || !std::isfinite(error[i])) {
      throw InputError("pareto_front_beyond_noise: point " + std::to_string(i) + " has a value that is not a finite number");
    }
    if (!(cost_lo[i] <= cost[i] && cost[i] <= cost_hi[i])) {
      throw InputError("pareto_front_beyond_noise: point " + std::to_string(i) + ": its median cost is outside its runs' range");
    }
  }
  // O(n^2): a study has tens of settings.
  auto dominates = [&](size_t j, size_t i) {
    const bool no_worse = cost[j] <= cost[i] && error[j] <= error[i];
    const bool better = cost_hi[j] < cost_lo[i] || error[j] < error[i] - error_noise;
    return no_worse && better;
  };
  std::vector<size_t> front;
  for (size_t i = 0; i < n; ++i) {
    bool dominated = false;
    for (size_t j = 0; j < n && !dominated; ++j) dominated = j != i && dominates(j, i);
    if (!dominated) front.push_back(i);
  }
  std::sort(front.begin(), front.end(), [&](size_t a, size_t b) {
    if (cost[a] != cost[b]) return cost[a] < cost[b];
    if (error[a] != error[b]) return error[a] < error[b];
    return a < b;
  });
  return front;
}

}  // namespace breaksim::report
