#include <gtest/gtest.h>
#include <png.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "core/error.hpp"
#include "report/plot.hpp"

namespace breaksim::report {
namespace {
namespace fs = std::filesystem;

// A fresh empty folder per test, removed afterwards.
class PlotTest : public ::testing::Test {
protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("breaksim_report_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  size_t entries() const { return static_cast<size_t>(std::distance(fs::directory_iterator(dir_), {})); }
  fs::path dir_;
};

struct Image {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::array<uint8_t, 3> at(uint32_t x, uint32_t y) const {
    const size_t i = 3 * (static_cast<size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// Reads the raw header (signature and IHDR) by hand, then the pixels with libpng.
Image read_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  std::array<unsigned char, 24> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const std::array<unsigned char, 8> sig = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(std::equal(sig.begin(), sig.end(), head.begin())) << "no PNG signature";
  EXPECT_EQ(std::string(head.begin() + 12, head.begin() + 16), "IHDR");
  auto be32 = [&](size_t o) {
    return (uint32_t(head[o]) << 24) | (uint32_t(head[o + 1]) << 16) | (uint32_t(head[o + 2]) << 8) | head[o + 3];
  };
  Image img;
  img.width = be32(16);
  img.height = be32(20);

  png_image pi{};
  pi.version = PNG_IMAGE_VERSION;
  EXPECT_NE(png_image_begin_read_from_file(&pi, path.c_str()), 0) << pi.message;
  pi.format = PNG_FORMAT_RGB;
  img.rgb.resize(PNG_IMAGE_SIZE(pi));
  EXPECT_NE(png_image_finish_read(&pi, nullptr, img.rgb.data(), 0, nullptr), 0) << pi.message;
  EXPECT_EQ(pi.width, img.width);
  EXPECT_EQ(pi.height, img.height);
  return img;
}

size_t distinct_colours(const Image& img, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1) {
  std::set<uint32_t> colours;
  for (uint32_t y = y0; y < y1; ++y)
    for (uint32_t x = x0; x < x1; ++x) {
      const auto c = img.at(x, y);
      colours.insert((uint32_t(c[0]) << 16) | (uint32_t(c[1]) << 8) | c[2]);
    }
  return colours.size();
}

// Number of pixels within `tol` (per channel) of colour c.
size_t count_near(const Image& img, std::array<int, 3> c, int tol = 12) {
  size_t n = 0;
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    if (std::abs(img.rgb[i] - c[0]) <= tol && std::abs(img.rgb[i + 1] - c[1]) <= tol && std::abs(img.rgb[i + 2] - c[2]) <= tol)
      ++n;
  }
  return n;
}

Series series(std::string label, Series::Style style, int colour, bool dashed = false) {
  Series s;
  s.label = std::move(label);
  s.style = style;
  s.colour_index = colour;
  s.dashed = dashed;
  return s;
}

constexpr std::array<int, 3> kBlue = {31, 119, 180}, kOrange = {255, 127, 14}, kWhite = {255, 255, 255};

// A breakage-probability-like chart: model line, simulated points with error bars, legend.
Chart probability_chart() {
  Chart c;
  c.title = "Breakage probability, copper ore 5.47 mm";
  c.x_label = "Specific impact energy (J/kg)";
  c.y_label = "Breakage probability (-)";
  c.y_range = AxisRange{0.0, 1.0};
  c.legend = LegendPosition::BottomRight;
  Series model = series("model", Series::Line, 0);
  for (int i = 0; i <= 50; ++i) {
    const double e = 20.0 * i;
    model.x.push_back(e);
    model.y.push_back(1.0 - std::exp(-std::pow(e / 500.0, 2.0)));
  }
  Series sim = series("simulated (95 % interval)", Series::Points, 1);
  for (double e : {100.0, 300.0, 500.0, 700.0, 900.0}) {
    const double p = 1.0 - std::exp(-std::pow(e / 520.0, 2.0));
    sim.x.push_back(e);
    sim.y.push_back(p);
    sim.y_low.push_back(std::max(0.0, p - 0.08));
    sim.y_high.push_back(std::min(1.0, p + 0.08));
  }
  c.series = {model, sim};
  return c;
}

Chart psd_chart(double t10) {
  Chart c;
  c.title = "Progeny, t#d10#u = " + std::to_string(static_cast<int>(t10)) + " %";
  c.x_label = "Size (m)";
  c.y_label = "Cumulative passing (mass %)";
  c.log_x = true;
  c.legend = LegendPosition::TopLeft;
  Series model = series("model", Series::Line, 0);
  Series sim = series("simulated", Series::LinePoints, 1, true);
  for (int i = 0; i <= 12; ++i) {
    const double x = 5.47e-3 / std::pow(std::sqrt(2.0), i);
    const double m = std::log10(100.0 / t10);
    model.x.push_back(x);
    model.y.push_back(std::min(100.0, t10 * std::pow(x / 5.47e-4, m)));
    sim.x.push_back(x);
    sim.y.push_back(std::min(100.0, 1.1 * t10 * std::pow(x / 5.47e-4, m)));
  }
  c.series = {model, sim};
  return c;
}

TEST_F(PlotTest, LinePointsErrorBarsAndLegendWriteAValidPng) {
  const std::string out = file("probability.png");
  write_png(probability_chart(), out);
  const Image img = read_png(out);
  EXPECT_EQ(img.width, 1000u);
  EXPECT_EQ(img.height, 700u);
  EXPECT_GT(distinct_colours(img, 0, 0, img.width, img.height), 10u);  // not one flat colour
  EXPECT_GT(count_near(img, kWhite), img.rgb.size() / 3 / 2);          // white background
  EXPECT_GT(count_near(img, kBlue), 300u);                             // the model line
  EXPECT_GT(count_near(img, kOrange), 100u);                           // the points and error bars
  EXPECT_EQ(entries(), 1u);                                            // no temporary file left
}

TEST_F(PlotTest, SizeIsHonouredAndAnExistingFileIsReplaced) {
  const std::string out = file("p.png");
  { std::ofstream(out) << "old"; }
  write_png(probability_chart(), out, 640, 480);
  const Image img = read_png(out);
  EXPECT_EQ(img.width, 640u);
  EXPECT_EQ(img.height, 480u);
  EXPECT_EQ(entries(), 1u);
}

// Largest distance (px) of the blue pixels' mean row per column from the straight line through
// the first and the last such column: about 0 for a straight drawn line.
double blue_line_curvature(const Image& img) {
  std::vector<std::pair<double, double>> pts;  // column, mean row
  for (uint32_t x = 0; x < img.width; ++x) {
    double rows = 0;
    int n = 0;
    for (uint32_t y = 0; y < img.height; ++y) {
      const auto c = img.at(x, y);
      if (std::abs(c[0] - kBlue[0]) <= 12 && std::abs(c[1] - kBlue[1]) <= 12 && std::abs(c[2] - kBlue[2]) <= 12) {
        rows += y;
        ++n;
      }
    }
    if (n) pts.emplace_back(x, rows / n);
  }
  EXPECT_GT(pts.size(), 100u) << "no blue line drawn";
  if (pts.size() < 2) return 1e9;
  const auto [x0, y0] = pts.front();
  const auto [x1, y1] = pts.back();
  double worst = 0;
  for (const auto& [x, y] : pts) worst = std::max(worst, std::abs(y - (y0 + (y1 - y0) * (x - x0) / (x1 - x0))));
  return worst;
}

// One blue line y = f(x) at x from 1e-4 to 1e-1 (ten points per decade), no legend.
Chart curve_chart(bool log_x, bool log_y, double (*f)(double)) {
  Chart c;
  c.title = "curve";
  c.log_x = log_x;
  c.log_y = log_y;
  c.legend = LegendPosition::None;
  Series s = series("", Series::Line, 0);
  for (int i = 0; i <= 30; ++i) {
    const double x = std::pow(10.0, -4.0 + 0.1 * i);
    s.x.push_back(x);
    s.y.push_back(f(x));
  }
  c.series = {s};
  return c;
}

TEST_F(PlotTest, LogAxesWork) {
  // The PSD chart (log x) draws both series.
  const std::string out = file("psd.png");
  write_png(psd_chart(20.0), out);
  const Image img = read_png(out);
  EXPECT_GT(count_near(img, kBlue), 200u);
  EXPECT_GT(count_near(img, kOrange), 100u);

  // A power law is straight on log-log axes and a logarithm on a log x axis; both are curved on
  // linear axes (the control: the measure sees the difference).
  auto power = [](double x) { return x * x; };
  auto logarithm = [](double x) { return std::log10(x) + 5.0; };
  write_png(curve_chart(true, true, power), file("loglog.png"));
  write_png(curve_chart(false, false, power), file("linlin.png"));
  write_png(curve_chart(true, false, logarithm), file("loglin.png"));
  write_png(curve_chart(false, false, logarithm), file("linlin2.png"));
  EXPECT_LT(blue_line_curvature(read_png(file("loglog.png"))), 3.0);
  EXPECT_LT(blue_line_curvature(read_png(file("loglin.png"))), 3.0);
  EXPECT_GT(blue_line_curvature(read_png(file("linlin.png"))), 50.0);
  EXPECT_GT(blue_line_curvature(read_png(file("linlin2.png"))), 50.0);

  // An explicit log range is honoured: the same power law over [1e-5, 1] in x covers less width.
  Chart wide = curve_chart(true, true, power);
  wide.x_range = AxisRange{1e-5, 1.0};
  write_png(wide, file("wide.png"));
  auto blue_columns = [](const Image& im) {
    std::set<uint32_t> cols;
    for (uint32_t y = 0; y < im.height; ++y)
      for (uint32_t x = 0; x < im.width; ++x) {
        const auto c = im.at(x, y);
        if (std::abs(c[0] - kBlue[0]) <= 12 && std::abs(c[1] - kBlue[1]) <= 12 && std::abs(c[2] - kBlue[2]) <= 12) cols.insert(x);
      }
    return cols.size();
  };
  const double ratio = static_cast<double>(blue_columns(read_png(file("wide.png")))) /
                       static_cast<double>(blue_columns(read_png(file("loglog.png"))));
  EXPECT_NEAR(ratio, 3.0 / 5.0 / (3.0 / 3.3), 0.08);  // 3 of 5 decades vs 3 of 3 padded by 5 % per side
}

TEST_F(PlotTest, PointsWithoutLabelsAndSinglePointSeries) {
  Chart c;
  c.title = "no legend";
  c.series.push_back(series("", Series::LinePoints, -1));
  c.series.back().x = {1.0};
  c.series.back().y = {2.0};
  c.series.push_back(series("", Series::Line, -1));  // flat: the y range is widened
  c.series.back().x = {1.0, 2.0};
  c.series.back().y = {2.0, 2.0};
  write_png(c, file("one.png"), 300, 200);
  EXPECT_EQ(read_png(file("one.png")).width, 300u);
}

// Expects write_png(c) to throw InputError whose message contains `needle`, leaving no file.
void expect_rejected(const Chart& c, const std::string& out, const std::string& needle) {
  try {
    write_png(c, out);
    ADD_FAILURE() << "no exception for: " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(PlotTest, InvalidChartsThrowAndLeaveNoFile) {
  const std::string out = file("bad.png");
  expect_rejected(Chart{}, out, "no series");

  Chart c = probability_chart();
  c.series[1].x.pop_back();
  expect_rejected(c, out, "4 x values but 5 y values");

  c = probability_chart();
  c.series[1].y_high.pop_back();
  expect_rejected(c, out, "error bars");

  c = probability_chart();
  c.series[0].x.clear();
  c.series[0].y.clear();
  expect_rejected(c, out, "no points");

  c = probability_chart();
  c.series[1].y[2] = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(c, out, "y[2] is not a finite number");

  c = probability_chart();
  c.series[0].x[3] = std::numeric_limits<double>::infinity();
  expect_rejected(c, out, "not a finite number");

  c = psd_chart(20.0);
  c.series[1].x[4] = 0.0;
  expect_rejected(c, out, "logarithmic");

  c = probability_chart();  // x starts at 0
  c.log_x = true;
  expect_rejected(c, out, "logarithmic");

  c = psd_chart(20.0);
  c.log_y = true;
  c.series[0].y_low.assign(c.series[0].y.size(), 0.0);
  c.series[0].y_high = c.series[0].y;
  expect_rejected(c, out, "y_low[0]");

  c = probability_chart();
  c.series[1].y_low[0] = c.series[1].y_high[0] + 0.1;
  expect_rejected(c, out, "y_low[0] > y_high[0]");

  c = probability_chart();
  c.y_range = AxisRange{1.0, 0.0};
  expect_rejected(c, out, "range");

  try {
    write_png(probability_chart(), out, 0, 700);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("image size"), std::string::npos);
  }
  EXPECT_EQ(entries(), 0u);
}

TEST_F(PlotTest, MessageNamesTheSeries) {
  Chart c = probability_chart();
  c.series[1].x.pop_back();
  try {
    write_png(c, file("bad.png"));
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.png"), std::string::npos) << m;
    EXPECT_NE(m.find("Breakage probability"), std::string::npos) << m;
    EXPECT_NE(m.find("series 2 \"simulated"), std::string::npos) << m;
  }
}

TEST_F(PlotTest, UnwritablePathsThrowAndLeaveNoFile) {
  EXPECT_THROW(write_png(probability_chart(), file("missing/folder/p.png")), InputError);
  { std::ofstream(file("plain_file")) << "x"; }
  EXPECT_THROW(write_png(probability_chart(), file("plain_file/p.png")), InputError);
  fs::create_directory(file("a_folder"));
  EXPECT_THROW(write_png(probability_chart(), file("a_folder")), InputError);
  EXPECT_THROW(write_png(probability_chart(), ""), InputError);
  EXPECT_EQ(entries(), 2u);  // plain_file and a_folder only
  EXPECT_TRUE(fs::is_empty(file("a_folder")));
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directory(file("read_only"));
    fs::permissions(file("read_only"), fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(write_png(probability_chart(), file("read_only/p.png")), InputError);
    fs::permissions(file("read_only"), fs::perms::owner_all);
    EXPECT_TRUE(fs::is_empty(file("read_only")));
  }
}

TEST_F(PlotTest, GridOfFourPanelsWritesOnePng) {
  std::vector<Chart> panels;
  for (double t10 : {10.0, 20.0, 30.0, 40.0}) panels.push_back(psd_chart(t10));
  const std::string out = file("grid.png");
  write_png_grid(panels, 2, 2, out, 1200, 900);
  EXPECT_EQ(entries(), 1u);
  const Image img = read_png(out);
  EXPECT_EQ(img.width, 1200u);
  EXPECT_EQ(img.height, 900u);
  for (uint32_t r = 0; r < 2; ++r)
    for (uint32_t q = 0; q < 2; ++q)  // every quadrant holds a drawing
      EXPECT_GT(distinct_colours(img, q * 600, r * 450, (q + 1) * 600, (r + 1) * 450), 10u) << r << "," << q;

  EXPECT_THROW(write_png_grid(panels, 1, 3, file("g2.png")), InputError);  // 4 charts, 3 cells
  EXPECT_THROW(write_png_grid({}, 2, 2, file("g2.png")), InputError);
  panels[2].series.clear();
  EXPECT_THROW(write_png_grid(panels, 2, 2, file("g2.png")), InputError);
  EXPECT_EQ(entries(), 1u);
  // Three charts in a 2x2 grid leave one cell blank.
  panels.pop_back();
  panels.pop_back();
  panels.push_back(probability_chart());
  write_png_grid(panels, 2, 2, file("g3.png"));
  EXPECT_EQ(read_png(file("g3.png")).width, 1600u);
}

TEST_F(PlotTest, CallsFromSeveralThreadsAreSerialised) {
  // Each chart drawn alone first: the reference pixels.
  std::vector<Image> reference;
  for (int t = 0; t < 3; ++t) {
    write_png(psd_chart(10.0 + 10 * t), file("r" + std::to_string(t) + ".png"), 400, 300);
    reference.push_back(read_png(file("r" + std::to_string(t) + ".png")));
  }
  EXPECT_NE(reference[0].rgb, reference[1].rgb);  // the charts differ, so a mix-up would show
  EXPECT_NE(reference[1].rgb, reference[2].rgb);
  // The same charts from three threads at once, twice each: every image is pixel for pixel its
  // reference (PLplot is not thread-safe; interleaved calls would draw into each other's streams).
  std::vector<std::thread> threads;
  for (int t = 0; t < 6; ++t) {
    threads.emplace_back(
        [this, t] { write_png(psd_chart(10.0 + 10 * (t % 3)), file("t" + std::to_string(t) + ".png"), 400, 300); });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 6; ++t) {
    const Image img = read_png(file("t" + std::to_string(t) + ".png"));
    EXPECT_EQ(img.height, 300u);
    EXPECT_TRUE(img.rgb == reference[static_cast<size_t>(t % 3)].rgb) << "thread " << t;
  }
  EXPECT_EQ(entries(), 9u);
}

// Without the pngcairo driver (simulated by pointing PLplot at an empty driver folder, in a
// freshly executed child process) write_png throws EnvironmentError naming the Debian package.
TEST_F(PlotTest, MissingDriverIsReported) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string out = file("p.png");
  EXPECT_EXIT(
      {
        ::setenv("PLPLOT_DRV_DIR", (dir_ / "no_drivers").c_str(), 1);
        int code = 2;  // 2: no exception
        try {
          write_png(probability_chart(), out);
        } catch (const EnvironmentError& e) {
          const std::string m = e.what();
          code = m.find("plplot-driver-cairo") != std::string::npos && !fs::exists(out) ? 0 : 1;
        }
        fs::remove_all(dir_);  // the child's own folder: TearDown does not run after _Exit
        std::_Exit(code);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(ParetoFront, HandMadeSet) {
  //                 0    1    2    3    4    5    6    7
  const std::vector<double> cost = {5.0, 1.0, 3.0, 2.0, 4.0, 3.0, 8.0, 2.0};
  const std::vector<double> error = {1.0, 9.0, 4.0, 6.0, 5.0, 2.0, 0.5, 7.0};
  // 1 (1,9), 3 (2,6), 5 (3,2), 0 (5,1), 6 (8,0.5); 7 is dominated by 3, 2 by 5, 4 by 5.
  EXPECT_EQ(pareto_front(cost, error), (std::vector<size_t>{1, 3, 5, 0, 6}));
}

TEST(ParetoFront, TiesAndEdgeCases) {
  EXPECT_TRUE(pareto_front({}, {}).empty());
  EXPECT_EQ(pareto_front({2.0}, {3.0}), (std::vector<size_t>{0}));
  // Identical points are both kept; same cost with larger error is dominated; same error with
  // larger cost is dominated.
  EXPECT_EQ(pareto_front({1.0, 1.0, 1.0, 2.0}, {5.0, 5.0, 6.0, 5.0}), (std::vector<size_t>{0, 1}));
  EXPECT_THROW(pareto_front({1.0, 2.0}, {1.0}), InputError);
  EXPECT_THROW(pareto_front({1.0, std::numeric_limits<double>::quiet_NaN()}, {1.0, 2.0}), InputError);
}

TEST(ParetoFront, BeyondNoiseWithoutNoiseIsThePlainFront) {
  const std::vector<double> cost = {5.0, 1.0, 3.0, 2.0, 4.0, 3.0, 8.0, 2.0};
  const std::vector<double> error = {1.0, 9.0, 4.0, 6.0, 5.0, 2.0, 0.5, 7.0};
  EXPECT_EQ(pareto_front_beyond_noise(cost, cost, cost, error, 0.0), pareto_front(cost, error));
  EXPECT_EQ(
      pareto_front_beyond_noise({1.0, 1.0, 1.0, 2.0}, {1.0, 1.0, 1.0, 2.0}, {1.0, 1.0, 1.0, 2.0}, {5.0, 5.0, 6.0, 5.0}, 0.0),
      pareto_front({1.0, 1.0, 1.0, 2.0}, {5.0, 5.0, 6.0, 5.0}));
}

TEST(ParetoFront, BeyondNoiseNeedsABetterPointToBeBetterBeyondTheNoise) {
  // The study's case: point 0 (median 26.5 s, runs 25.2-27.5, error 0.87); point 1 slightly
  // faster and more accurate on the medians (26.4 s, runs 24.6-29.5, error 0.85), within both
  // noises (error noise 0.27): 1 dominates 0 on the medians only.
  const std::vector<double> cost = {26.5, 26.4}, lo = {25.2, 24.6}, hi = {27.5, 29.5}, error = {0.87, 0.85};
  EXPECT_EQ(pareto_front(cost, error), (std::vector<size_t>{1}));
  EXPECT_EQ(pareto_front_beyond_noise(cost, lo, hi, error, 0.27), (std::vector<size_t>{1, 0}));
  // Faster beyond the runs' spread (slowest run 25.1 s < 25.2 s) and no less accurate: dominates.
  EXPECT_EQ(pareto_front_beyond_noise({26.5, 24.0}, {25.2, 23.5}, {27.5, 25.1}, error, 0.27), (std::vector<size_t>{1}));
  // More accurate beyond the error noise, no slower on the medians: dominates.
  EXPECT_EQ(pareto_front_beyond_noise(cost, lo, hi, {0.87, 0.5}, 0.27), (std::vector<size_t>{1}));
  // Faster beyond the spread but less accurate: a trade-off, both on the front.
  EXPECT_EQ(pareto_front_beyond_noise({26.5, 18.2}, {25.2, 17.5}, {27.5, 19.8}, {0.87, 1.0}, 0.27), (std::vector<size_t>{1, 0}));
  EXPECT_THROW(pareto_front_beyond_noise(cost, lo, hi, error, -1.0), InputError);
  EXPECT_THROW(pareto_front_beyond_noise(cost, hi, hi, error, 0.0), InputError);  // a median below its runs
  EXPECT_THROW(pareto_front_beyond_noise(cost, lo, hi, {0.87}, 0.0), InputError);
}

}  // namespace
}  // namespace breaksim::report
