#pragma once
/// \file 2-D charts written as PNG files (PLplot, "pngcairo" driver).
///
/// A Chart is a plain description (no PLplot types): title, axis labels, log or linear axes,
/// optional axis ranges and a list of Series (lines, points, points with error bars).
/// write_png() validates it, renders it with PLplot into a temporary file next to the target
/// and renames that into place, so a failed call leaves no file. Every failure (invalid chart,
/// unwritable path, missing PLplot driver) throws InputError with a message naming the file,
/// chart and series at fault.
///
/// Text (titles, labels, legend entries) goes through PLplot's text escapes: '#' starts an
/// escape sequence, e.g. "t#d10#u (%)" for a subscript, "m#u3#d" for a superscript, "##" for '#'.
///
/// PLplot has process-wide state: the functions here serialise on one internal mutex and use a
/// fresh PLplot stream per call, so they may be called from any thread (one at a time runs);
/// other code in the process must not drive PLplot concurrently.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace breaksim::report {

/// One data set of a chart.
struct Series {
  /// How the points are drawn.
  enum Style {
    Line,        ///< a polyline through the points, in the given order
    Points,      ///< a marker at each point
    LinePoints,  ///< both
  };
  std::string label;         ///< legend entry; empty: not in the legend
  std::vector<double> x, y;  ///< data, same length >= 1, finite (positive on a log axis)
  /// Optional vertical error bars (e.g. a 95 % interval): both empty, or both the length of y,
  /// finite, y_low[i] <= y_high[i] (positive on a log y axis).
  std::vector<double> y_low, y_high;
  Style style = Line;  ///< drawing style
  /// Colour: index into the report palette (0 blue, 1 orange, 2 green, 3 red, 4 purple,
  /// 5 brown, 6 pink, 7 grey, 8 olive, 9 cyan; taken modulo 10). Negative: the series'
  /// position in Chart::series.
  int colour_index = -1;
  bool dashed = false;  ///< dashed line (Line, LinePoints)
};

/// Where the legend goes: inside the plot area at a corner, or nowhere.
enum class LegendPosition { TopLeft, TopRight, BottomLeft, BottomRight, None };

/// A closed axis range [min, max] in data units, min < max (both > 0 on a log axis).
struct AxisRange {
  double min = 0.0, max = 1.0;
};

/// A 2-D chart. Labels should carry units, e.g. "Specific impact energy (J/kg)".
struct Chart {
  std::string title, x_label, y_label;
  bool log_x = false;  ///< logarithmic x axis (decades)
  bool log_y = false;  ///< logarithmic y axis (decades)
  /// Axis ranges; unset: from the data (with error bars), padded by 5 % of the span (in decades
  /// on a log axis, widened to whole decades when no decade would be inside).
  std::optional<AxisRange> x_range, y_range;
  std::vector<Series> series;                        ///< at least one, each with at least one point
  LegendPosition legend = LegendPosition::TopRight;  ///< ignored if no series has a label
};

/// Renders `chart` as a PNG of width_px x height_px pixels at `path` (replacing an existing
/// file) through a temporary file in the same folder and a rename.
/// Throws InputError (and leaves no file) if the chart is invalid (no series, an empty series,
/// x/y or error-bar length mismatch, NaN or infinity, a non-positive value on a log axis, an
/// empty or inverted axis range), the size is outside 16..8192 px, the folder of `path` does
/// not exist or is not writable, or the PLplot "pngcairo" driver is not installed.
void write_png(const Chart& chart, const std::string& path, int width_px = 1000, int height_px = 700);

/// Renders several charts as panels of one PNG, `rows` x `cols`, filled row by row
/// (charts.size() <= rows * cols; unused cells stay blank). Same validation, atomicity and
/// errors as write_png(); width_px x height_px is the size of the whole image.
void write_png_grid(const std::vector<Chart>& charts, int rows, int cols, const std::string& path, int width_px = 1600,
                    int height_px = 1200);

/// Indices of the Pareto-optimal points when both `cost` and `error` are minimised: the points
/// that no other point dominates (no worse in both, better in one). Identical points are all
/// kept. Sorted by ascending cost (ties by error, then index). Throws InputError if the lengths
/// differ or a value is NaN or infinite.
std::vector<std::size_t> pareto_front(const std::vector<double>& cost, const std::vector<double>& error);

/// The Pareto front when the costs are noisy (repeated runs) and the errors carry a noise floor:
/// point j dominates point i when it is no worse on the medians (cost[j] <= cost[i] and
/// error[j] <= error[i]) and better beyond the noise in one of the two: its slowest run faster
/// than i's fastest (cost_hi[j] < cost_lo[i]), or its error lower by more than `error_noise`
/// (error[j] < error[i] - error_noise). cost is the median of each point's runs, cost_lo and
/// cost_hi their smallest and largest. With no spread and no error noise this is
/// pareto_front(). Returns the indices of the points no other point dominates, sorted as
/// pareto_front(). Throws InputError if the lengths differ, a value is not finite, a median is
/// outside its runs' range or error_noise is negative.
std::vector<std::size_t> pareto_front_beyond_noise(const std::vector<double>& cost, const std::vector<double>& cost_lo,
                                                   const std::vector<double>& cost_hi, const std::vector<double>& error,
                                                   double error_noise);

}  // namespace breaksim::report
