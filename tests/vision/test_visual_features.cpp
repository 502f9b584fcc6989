// Visual features (Zhou et al. 2012 §6.2): names, colour scaling, Haar responses and the texture
// features (local standard deviations) against brute-force window sums with replicated borders,
// edges, constants, errors.
#include "terramap/vision/visual_features.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "test_util.hpp"

using terramap::computeVisualFeatures;
using terramap::kNumVisualFeatures;
using terramap::VisualFeatureParams;

namespace {

cv::Mat randomImage(int rows, int cols, unsigned seed) {
  cv::Mat img(rows, cols, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

/// Grey in [0, 1] exactly as documented: BGR2GRAY of the float image.
cv::Mat greyOf(const cv::Mat& bgr8) {
  cv::Mat f, g;
  bgr8.convertTo(f, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
  return g;
}

/// Grey value with replicated borders.
double at(const cv::Mat& g, int y, int x) {
  y = std::clamp(y, 0, g.rows - 1);
  x = std::clamp(x, 0, g.cols - 1);
  return g.at<float>(y, x);
}

/// Mean of g over rows [r0, r1] x cols [c0, c1] (inclusive), replicated borders.
double boxMean(const cv::Mat& g, int r0, int r1, int c0, int c1) {
  double s = 0;
  int n = 0;
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      s += at(g, r, c);
      ++n;
    }
  return s / n;
}

/// Brute-force Haar response; orient 0 vertical, 1 horizontal, 2 diagonal.
double bruteHaar(const cv::Mat& g, int y, int x, int n, int orient) {
  const int h = n / 2;
  if (orient == 0) return boxMean(g, y - h, y + h, x - h, x - 1) - boxMean(g, y - h, y + h, x + 1, x + h);
  if (orient == 1) return boxMean(g, y - h, y - 1, x - h, x + h) - boxMean(g, y + 1, y + h, x - h, x + h);
  const double tl = boxMean(g, y - h, y - 1, x - h, x - 1);
  const double br = boxMean(g, y + 1, y + h, x + 1, x + h);
  const double tr = boxMean(g, y - h, y - 1, x + 1, x + h);
  const double bl = boxMean(g, y + 1, y + h, x - h, x - 1);
  return (tl + br) / 2 - (tr + bl) / 2;  // equal-size quadrants: mean of the union
}

}  // namespace

TEST(VisualFeatures, NamesAndCount) {
  EXPECT_EQ(kNumVisualFeatures, 18);
  EXPECT_EQ(terramap::kNumPaperVisualFeatures, 15);
  const auto& names = terramap::visualFeatureNames();
  ASSERT_EQ(names.size(), 18u);
  const std::array<std::string, 18> expected{{"R", "G", "B", "H", "S", "V", "haar_v3", "haar_h3",
                                              "haar_d3", "haar_v7", "haar_h7", "haar_d7",
                                              "haar_v11", "haar_h11", "haar_d11", "std3", "std7", "std11"}};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), 18u);
  for (int i = 0; i < 18; ++i) EXPECT_EQ(terramap::visualFeatureIndex(names[i]), i);
  EXPECT_THROW(terramap::visualFeatureIndex("haar_x5"), terramap::Error);
}

TEST(VisualFeatures, AllMapsFloatImageSize) {
  const cv::Mat img = randomImage(13, 17, 3);
  std::vector<cv::Mat> out;
  computeVisualFeatures(img, VisualFeatureParams{}, out);
  ASSERT_EQ(out.size(), 18u);
  for (const auto& m : out) {
    EXPECT_EQ(m.type(), CV_32F);
    EXPECT_EQ(m.rows, 13);
    EXPECT_EQ(m.cols, 17);
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) EXPECT_TRUE(std::isfinite(m.at<float>(y, x)));
  }
  for (int i = 0; i < 6; ++i) {  // colour maps in [0, 1], H in [0, 1)
    double lo, hi;
    cv::minMaxLoc(out[i], &lo, &hi);
    EXPECT_GE(lo, 0.0) << i;
    EXPECT_LE(hi, 1.0) << i;
  }
  double lo, hi;
  cv::minMaxLoc(out[terramap::kFeatH], &lo, &hi);
  EXPECT_LT(hi, 1.0);
  for (int i = 6; i < 15; ++i) {  // Haar in [-1, 1]
    cv::minMaxLoc(out[i], &lo, &hi);
    EXPECT_GE(lo, -1.0) << i;
    EXPECT_LE(hi, 1.0) << i;
  }
  for (int i = terramap::kFeatStd0; i <= terramap::kFeatStd2; ++i) {  // std in [0, 0.5]
    cv::minMaxLoc(out[i], &lo, &hi);
    EXPECT_GE(lo, 0.0) << i;
    EXPECT_LE(hi, 0.5 + 1e-6) << i;
  }
}

TEST(VisualFeatures, ColourHandValues) {
  // 2x3 image, BGR order: red, green, blue / white, black, (B=51, G=102, R=204).
  cv::Mat img(2, 3, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  img.at<cv::Vec3b>(0, 1) = {0, 255, 0};
  img.at<cv::Vec3b>(0, 2) = {255, 0, 0};
  img.at<cv::Vec3b>(1, 0) = {255, 255, 255};
  img.at<cv::Vec3b>(1, 1) = {0, 0, 0};
  img.at<cv::Vec3b>(1, 2) = {51, 102, 204};
  std::vector<cv::Mat> out;
  computeVisualFeatures(img, VisualFeatureParams{}, out);
  struct Expect { int y, x; double r, g, b, h, s, v; };
  // (204, 102, 51): max 204, min 51, S = 153/204 = 0.75, V = 0.8,
  // H = 60 * (G - B) / (max - min) = 60 * 51 / 153 = 20 degrees -> 20/360.
  const Expect e[] = {
      {0, 0, 1, 0, 0, 0.0, 1, 1},
      {0, 1, 0, 1, 0, 1.0 / 3, 1, 1},
      {0, 2, 0, 0, 1, 2.0 / 3, 1, 1},
      {1, 0, 1, 1, 1, 0.0, 0, 1},
      {1, 1, 0, 0, 0, 0.0, 0, 0},
      {1, 2, 0.8, 0.4, 0.2, 20.0 / 360, 0.75, 0.8},
  };
  for (const auto& p : e) {
    const double want[6] = {p.r, p.g, p.b, p.h, p.s, p.v};
    for (int i = 0; i < 6; ++i)
      EXPECT_NEAR(out[i].at<float>(p.y, p.x), want[i], 1e-5)
          << terramap::visualFeatureNames()[i] << " at (" << p.y << "," << p.x << ")";
  }
}

TEST(VisualFeatures, ColourMatchesOpenCv) {
  // Every hue sextant: R, G, B against the channels / 255, H, S, V against OpenCV's float
  // COLOR_BGR2HSV (H in degrees / 360).
  const cv::Mat img = randomImage(30, 40, 9);
  std::vector<cv::Mat> out;
  computeVisualFeatures(img, VisualFeatureParams{}, out);
  cv::Mat f, hsv, ch[3], hc[3];
  img.convertTo(f, CV_32FC3, 1.0 / 255.0);
  cv::split(f, ch);
  cv::cvtColor(f, hsv, cv::COLOR_BGR2HSV);
  cv::split(hsv, hc);
  hc[0] *= 1.0 / 360.0;
  EXPECT_LT(cv::norm(out[terramap::kFeatR], ch[2], cv::NORM_INF), 1e-6);
  EXPECT_LT(cv::norm(out[terramap::kFeatG], ch[1], cv::NORM_INF), 1e-6);
  EXPECT_LT(cv::norm(out[terramap::kFeatB], ch[0], cv::NORM_INF), 1e-6);
  EXPECT_LT(cv::norm(out[terramap::kFeatH], hc[0], cv::NORM_INF), 1e-5);
  EXPECT_LT(cv::norm(out[terramap::kFeatS], hc[1], cv::NORM_INF), 1e-5);
  EXPECT_LT(cv::norm(out[terramap::kFeatV], hc[2], cv::NORM_INF), 1e-6);
}

TEST(VisualFeatures, ReusesOutputBuffers) {
  const cv::Mat a = randomImage(30, 40, 1), b = randomImage(30, 40, 2);
  std::vector<cv::Mat> out, fresh;
  computeVisualFeatures(a, VisualFeatureParams{}, out);
  std::vector<const uchar*> data;
  for (const auto& m : out) data.push_back(m.data);
  computeVisualFeatures(b, VisualFeatureParams{}, out);
  computeVisualFeatures(b, VisualFeatureParams{}, fresh);
  for (int i = 0; i < kNumVisualFeatures; ++i) {
    EXPECT_EQ(out[i].data, data[i]) << i;
    EXPECT_EQ(cv::norm(out[i], fresh[i], cv::NORM_INF), 0.0) << i;
  }
  // Another size reallocates; stale maps of another type are replaced.
  out[3] = cv::Mat(5, 5, CV_8U);
  computeVisualFeatures(randomImage(8, 9, 3), VisualFeatureParams{}, out);
  for (const auto& m : out) {
    EXPECT_EQ(m.type(), CV_32F);
    EXPECT_EQ(m.size(), cv::Size(9, 8));
  }
  // A failing call leaves out untouched.
  EXPECT_THROW(computeVisualFeatures(cv::Mat(), VisualFeatureParams{}, out), terramap::Error);
  EXPECT_EQ(out.size(), 18u);
  EXPECT_EQ(out[0].size(), cv::Size(9, 8));
}

TEST(VisualFeatures, HaarEqualsBruteForce) {
  const cv::Mat img = randomImage(30, 40, 42);  // 40 wide, 30 high
  const cv::Mat g = greyOf(img);
  std::vector<cv::Mat> out;
  const VisualFeatureParams params;
  computeVisualFeatures(img, params, out);
  for (int s = 0; s < 3; ++s)
    for (int o = 0; o < 3; ++o) {
      const int idx = terramap::kFeatHaarV0 + 3 * s + o;
      double max_err = 0;
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
          max_err = std::max(max_err, std::abs(out[idx].at<float>(y, x) -
                                               bruteHaar(g, y, x, params.haar_sizes[s], o)));
      EXPECT_LT(max_err, 1e-5) << terramap::visualFeatureNames()[idx];
    }
}

TEST(VisualFeatures, HaarCustomSizesEqualBruteForce) {
  const cv::Mat img = randomImage(9, 12, 7);  // windows larger than the image
  const cv::Mat g = greyOf(img);
  VisualFeatureParams params;
  params.haar_sizes = {{5, 21, 63}};
  std::vector<cv::Mat> out;
  computeVisualFeatures(img, params, out);
  for (int s = 0; s < 3; ++s)
    for (int o = 0; o < 3; ++o) {
      const int idx = terramap::kFeatHaarV0 + 3 * s + o;
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
          ASSERT_NEAR(out[idx].at<float>(y, x), bruteHaar(g, y, x, params.haar_sizes[s], o), 1e-5)
              << "size " << params.haar_sizes[s] << " orient " << o << " at " << y << "," << x;
    }
}

TEST(VisualFeatures, VerticalStepEdge) {
  // Left half black (grey 0), right half white (grey 1), edge between columns 9 and 10.
  cv::Mat img(20, 20, CV_8UC3, cv::Scalar(0, 0, 0));
  img(cv::Rect(10, 0, 10, 20)).setTo(cv::Scalar(255, 255, 255));
  std::vector<cv::Mat> out;
  computeVisualFeatures(img, VisualFeatureParams{}, out);
  const int y = 10;
  // 3x3 at x = 9: left col 8 (0), right col 10 (1) -> -1; at x = 10: left col 9, right col 11 -> -1.
  EXPECT_NEAR(out[terramap::kFeatHaarV0].at<float>(y, 9), -1.0, 1e-6);
  EXPECT_NEAR(out[terramap::kFeatHaarV0].at<float>(y, 10), -1.0, 1e-6);
  EXPECT_NEAR(out[terramap::kFeatHaarV0].at<float>(y, 5), 0.0, 1e-6);
  // 7x7 (half 3) at x = 9: left cols 6..8 all 0; right cols 10..12 all 1 -> -1.
  EXPECT_NEAR(out[terramap::kFeatHaarV1].at<float>(y, 9), -1.0, 1e-6);
  // 7x7 at x = 8: left cols 5..7 (0), right cols 9..11 (0, 1, 1) -> -2/3.
  EXPECT_NEAR(out[terramap::kFeatHaarV1].at<float>(y, 8), -2.0 / 3, 1e-6);
  // 11x11 (half 5) at x = 7: right cols 8..12 -> 3 of 5 white -> -0.6.
  EXPECT_NEAR(out[terramap::kFeatHaarV2].at<float>(y, 7), -0.6, 1e-6);
  // Mirrored edge (bright left) flips the sign.
  cv::Mat flipped;
  cv::flip(img, flipped, 1);
  std::vector<cv::Mat> out2;
  computeVisualFeatures(flipped, VisualFeatureParams{}, out2);
  EXPECT_NEAR(out2[terramap::kFeatHaarV0].at<float>(y, 10), 1.0, 1e-6);
  // No horizontal or diagonal response to a vertical edge, anywhere.
  for (int s = 0; s < 3; ++s) {
    double lo, hi;
    cv::minMaxLoc(out[terramap::kFeatHaarH0 + 3 * s], &lo, &hi);
    EXPECT_LT(std::max(std::abs(lo), std::abs(hi)), 1e-6);
    cv::minMaxLoc(out[terramap::kFeatHaarD0 + 3 * s], &lo, &hi);
    EXPECT_LT(std::max(std::abs(lo), std::abs(hi)), 1e-6);
  }
}

TEST(VisualFeatures, HorizontalStepEdge) {
  cv::Mat img(20, 20, CV_8UC3, cv::Scalar(0, 0, 0));
  img(cv::Rect(0, 10, 20, 10)).setTo(cv::Scalar(255, 255, 255));  // bottom white
  std::vector<cv::Mat> out;
  computeVisualFeatures(img, VisualFeatureParams{}, out);
  EXPECT_NEAR(out[terramap::kFeatHaarH0].at<float>(10, 5), -1.0, 1e-6);
  double lo, hi;
  cv::minMaxLoc(out[terramap::kFeatHaarV0], &lo, &hi);
  EXPECT_LT(std::max(std::abs(lo), std::abs(hi)), 1e-6);
}

TEST(VisualFeatures, CheckerboardDiagonal) {
  // Quadrant pattern: top-left and bottom-right white around the centre (10, 10).
  cv::Mat img(21, 21, CV_8UC3, cv::Scalar(0, 0, 0));
  img(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(255, 255, 255));
  img(cv::Rect(11, 11, 10, 10)).setTo(cv::Scalar(255, 255, 255));
  std::vector<cv::Mat> out;
  computeVisualFeatures(img, VisualFeatureParams{}, out);
  for (int s = 0; s < 3; ++s)
    EXPECT_NEAR(out[terramap::kFeatHaarD0 + 3 * s].at<float>(10, 10), 1.0, 1e-6) << s;
}

TEST(VisualFeatures, ConstantImageZeroHaar) {
  const cv::Mat img(25, 31, CV_8UC3, cv::Scalar(37, 140, 211));
  std::vector<cv::Mat> out;
  computeVisualFeatures(img, VisualFeatureParams{}, out);
  for (int i = terramap::kFeatHaarV0; i < kNumVisualFeatures; ++i) {
    double lo, hi;
    cv::minMaxLoc(out[i], &lo, &hi);
    EXPECT_LT(std::max(std::abs(lo), std::abs(hi)), 1e-6) << terramap::visualFeatureNames()[i];
  }
}

TEST(VisualFeatures, SelectedEqualsFull) {
  const cv::Mat img = randomImage(30, 40, 5);
  std::vector<cv::Mat> full, sel;
  computeVisualFeatures(img, VisualFeatureParams{}, full);
  const std::vector<int> idx{terramap::kFeatS, terramap::kFeatB, terramap::kFeatHaarD2,
                             terramap::kFeatHaarV0, terramap::kFeatHaarH1};
  const auto mask = terramap::visualFeatureMask(idx);
  computeVisualFeatures(img, VisualFeatureParams{}, mask, sel);
  ASSERT_EQ(sel.size(), 18u);
  for (int i = 0; i < kNumVisualFeatures; ++i) {
    if (!mask[i]) {
      EXPECT_TRUE(sel[i].empty()) << i;
      continue;
    }
    ASSERT_FALSE(sel[i].empty()) << i;
    EXPECT_EQ(cv::norm(sel[i], full[i], cv::NORM_INF), 0.0) << i;
  }
  // Only small windows enabled: the padding is smaller, values unchanged.
  const auto small = terramap::visualFeatureMask({terramap::kFeatHaarV0, terramap::kFeatHaarD0});
  computeVisualFeatures(img, VisualFeatureParams{}, small, sel);
  EXPECT_EQ(cv::norm(sel[terramap::kFeatHaarV0], full[terramap::kFeatHaarV0], cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(sel[terramap::kFeatHaarD0], full[terramap::kFeatHaarD0], cv::NORM_INF), 0.0);
  EXPECT_THROW(terramap::visualFeatureMask({18}), terramap::Error);
  EXPECT_THROW(terramap::visualFeatureMask({-1}), terramap::Error);
}

/// Brute-force standard deviation of g over the n x n window at (y, x), replicated borders.
double bruteStd(const cv::Mat& g, int y, int x, int n) {
  const int h = n / 2;
  const double m = boxMean(g, y - h, y + h, x - h, x + h);
  double s = 0;
  for (int r = y - h; r <= y + h; ++r)
    for (int c = x - h; c <= x + h; ++c) s += (at(g, r, c) - m) * (at(g, r, c) - m);
  return std::sqrt(s / (n * n));
}

TEST(VisualFeatures, TextureEqualsBruteForceOfTheUnsmoothedImage) {
  const cv::Mat img = randomImage(24, 33, 17);
  const cv::Mat g = greyOf(img);
  for (int smoothing : {1, 5}) {
    VisualFeatureParams params;
    params.haar_sizes = {{3, 9, 25}};  // 25: wider than the image is high
    params.smoothing = smoothing;      // the texture ignores the box pre-filter
    std::vector<cv::Mat> out;
    computeVisualFeatures(img, params, out);
    for (int s = 0; s < 3; ++s) {
      const int idx = terramap::kFeatStd0 + s;
      ASSERT_EQ(out[idx].type(), CV_32F);
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
          ASSERT_NEAR(out[idx].at<float>(y, x), bruteStd(g, y, x, params.haar_sizes[s]), 1e-5)
              << "smoothing " << smoothing << " size " << params.haar_sizes[s] << " at " << y << "," << x;
    }
    // Only a texture map asked for: the same values, the rest not computed.
    std::vector<cv::Mat> one;
    computeVisualFeatures(img, params, terramap::visualFeatureMask({terramap::kFeatStd1}), one);
    for (int i = 0; i < kNumVisualFeatures; ++i) EXPECT_EQ(one[i].empty(), i != terramap::kFeatStd1) << i;
    EXPECT_EQ(cv::norm(one[terramap::kFeatStd1], out[terramap::kFeatStd1], cv::NORM_INF), 0.0);
    // Called again with the same vector: the texture maps keep their buffers.
    const uchar* buf = out[terramap::kFeatStd2].data;
    computeVisualFeatures(img, params, out);
    EXPECT_EQ(out[terramap::kFeatStd2].data, buf) << smoothing;
  }
  // A flat image has no texture; a checkerboard of 0 / 255 has the largest, 0.5.
  std::vector<cv::Mat> flat, board;
  computeVisualFeatures(cv::Mat(10, 10, CV_8UC3, cv::Scalar(90, 120, 30)), VisualFeatureParams{}, flat);
  for (int s = 0; s < 3; ++s) EXPECT_LT(cv::norm(flat[terramap::kFeatStd0 + s], cv::NORM_INF), 1e-6);
  cv::Mat chk(12, 12, CV_8UC3);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 12; ++x) chk.at<cv::Vec3b>(y, x) = (x + y) % 2 ? cv::Vec3b(255, 255, 255) : cv::Vec3b(0, 0, 0);
  computeVisualFeatures(chk, VisualFeatureParams{}, board);
  EXPECT_NEAR(board[terramap::kFeatStd0].at<float>(6, 6), std::sqrt(0.25 - 1.0 / 324), 1e-5);  // 3x3: 4 or 5 of 9 white
}

TEST(VisualFeatures, NonContinuousInput) {
  const cv::Mat big = randomImage(40, 50, 11);
  const cv::Mat roi = big(cv::Rect(5, 7, 30, 20));  // a view, not continuous
  ASSERT_FALSE(roi.isContinuous());
  std::vector<cv::Mat> a, b;
  computeVisualFeatures(roi, VisualFeatureParams{}, a);
  computeVisualFeatures(roi.clone(), VisualFeatureParams{}, b);
  for (int i = 0; i < kNumVisualFeatures; ++i) EXPECT_EQ(cv::norm(a[i], b[i], cv::NORM_INF), 0.0);
}

TEST(VisualFeatures, Errors) {
  std::vector<cv::Mat> out;
  const VisualFeatureParams ok;
  EXPECT_THROW(computeVisualFeatures(cv::Mat(), ok, out), terramap::Error);
  EXPECT_THROW(computeVisualFeatures(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), ok, out),
               terramap::Error);
  EXPECT_THROW(computeVisualFeatures(cv::Mat(4, 4, CV_32FC3, cv::Scalar(0, 0, 0)), ok, out),
               terramap::Error);
  EXPECT_THROW(computeVisualFeatures(cv::Mat(4, 4, CV_8UC4, cv::Scalar(0, 0, 0, 0)), ok, out),
               terramap::Error);
  const cv::Mat img(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int bad : {4, 1, 2, 0, -3, 65, 64}) {
    VisualFeatureParams p;
    p.haar_sizes[1] = bad;
    EXPECT_THROW(p.validate(), terramap::Error) << bad;
    EXPECT_THROW(computeVisualFeatures(img, p, out), terramap::Error) << bad;
  }
  VisualFeatureParams edge;
  edge.haar_sizes = {{3, 63, 5}};
  EXPECT_NO_THROW(edge.validate());
  try {
    computeVisualFeatures(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)), ok, out);
    FAIL();
  } catch (const terramap::Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}
