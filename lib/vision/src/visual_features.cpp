// Dense visual features (Zhou et al. 2012 §6.2): colour channels and integral-image Haar responses.
#include "terramap/vision/visual_features.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>  // cv::integral

#include "terramap/core/error.hpp"

namespace terramap {

const std::array<std::string, kNumVisualFeatures>& visualFeatureNames() {
  static const std::array<std::string, kNumVisualFeatures> names{
      {"R", "G", "B", "H", "S", "V", "haar_v3", "haar_h3", "haar_d3", "haar_v7", "haar_h7",
       "haar_d7", "haar_v11", "haar_h11", "haar_d11", "std3", "std7", "std11"}};
  return names;
}

int visualFeatureIndex(const std::string& name) {
  const auto& names = visualFeatureNames();
  for (int i = 0; i < kNumVisualFeatures; ++i)
    if (names[i] == name) return i;
  throw Error("unknown visual feature '" + name + "'");
}

const Settings<VisualFeatureParams>& VisualFeatureParams::settings() {
  using P = VisualFeatureParams;
  static const Settings<P> t = {
      setting::integers<P>(setting::info("haar_sizes", SettingType::kReals, "px", range::closed(3, 63),
                                         "Haar window sizes of scales 0, 1, 2, each odd (paper 3, 7, 11)", ""),
                           [](auto& p) -> auto& { return p.haar_sizes; }),
      setting::number<P>("smoothing", [](auto& p) -> auto& { return p.smoothing; }, "px", range::closed(1, 255),
                         "box pre-filter of the image before every feature, odd (1 = none, the paper's)"),
  };
  return t;
}

void VisualFeatureParams::validate() const {
  checkSettings(settings(), *this, "visual features");
  for (int i = 0; i < 3; ++i) {
    const int n = haar_sizes[i];
    require(n % 2 == 1,
            "haar_sizes[" + std::to_string(i) + "] = " + std::to_string(n) +
                ": must be odd");
  }
  require(smoothing % 2 == 1, "visual feature smoothing = " + std::to_string(smoothing) + ": must be odd");
}

VisualFeatureParams scaledVisualFeatureParams(int width) {
  require(width > 0, "scaledVisualFeatureParams: width must be > 0");
  auto odd = [](double v, int lo) {
    int n = int(std::lround(v));
    if (n % 2 == 0) n += (v >= n ? 1 : -1);
    return std::max(n, lo);
  };
  VisualFeatureParams p;
  const double s = width / 640.0;
  const int base[3] = {3, 7, 11};
  for (int i = 0; i < 3; ++i) p.haar_sizes[size_t(i)] = std::min(odd(base[i] * s, 3), 63);
  p.smoothing = std::min(odd(width / 64.0, 1), 255);
  return p;
}

VisualFeatureMask allVisualFeatures() {
  VisualFeatureMask m;
  m.fill(true);
  return m;
}

VisualFeatureMask visualFeatureMask(const std::vector<int>& indices) {
  VisualFeatureMask m;
  m.fill(false);
  for (int i : indices) {
    require(i >= 0 && i < kNumVisualFeatures,
            "visual feature index " + std::to_string(i) + " out of [0, " + std::to_string(kNumVisualFeatures) + ")");
    m[i] = true;
  }
  return m;
}

namespace {

/// Haar responses of one window size over the whole image from the integral image `ii` (CV_64F)
/// of the grey image padded by `pad` on every side. Writes the maps whose pointer is non-null.
void haarMaps(const cv::Mat& ii, int pad, int rows, int cols, int n, cv::Mat* v, cv::Mat* h,
              cv::Mat* d) {
  const int half = n / 2;
  const double inv_half_area = 1.0 / (static_cast<double>(half) * n);    // h*n pixels a half
  const double inv_diag_area = 1.0 / (2.0 * half * half);                // two quadrants
  for (int y = 0; y < rows; ++y) {
    // Integral rows (boundaries): the window's rows are [y-half, y+half] in image coordinates,
    // [y+pad-half, y+pad+half] in padded ones; row boundary r means "rows before r".
    const int yp = y + pad;
    const double* ra = ii.ptr<double>(yp - half);     // top edge
    const double* rb = ii.ptr<double>(yp);            // end of the top half (excl. centre row)
    const double* rc = ii.ptr<double>(yp + 1);        // start of the bottom half
    const double* rd = ii.ptr<double>(yp + half + 1); // bottom edge
    float* pv = v ? v->ptr<float>(y) : nullptr;
    float* ph = h ? h->ptr<float>(y) : nullptr;
    float* pd = d ? d->ptr<float>(y) : nullptr;
    for (int x = 0; x < cols; ++x) {
      const int xp = x + pad;
      const int A = xp - half, B = xp, C = xp + 1, D = xp + half + 1;
      if (pv) {
        const double left = rd[B] - ra[B] - rd[A] + ra[A];
        const double right = rd[D] - ra[D] - rd[C] + ra[C];
        pv[x] = static_cast<float>((left - right) * inv_half_area);
      }
      if (ph) {
        const double top = rb[D] - ra[D] - rb[A] + ra[A];
        const double bottom = rd[D] - rc[D] - rd[A] + rc[A];
        ph[x] = static_cast<float>((top - bottom) * inv_half_area);
      }
      if (pd) {
        const double tl = rb[B] - ra[B] - rb[A] + ra[A];
        const double tr = rb[D] - ra[D] - rb[C] + ra[C];
        const double bl = rd[B] - rc[B] - rd[A] + rc[A];
        const double br = rd[D] - rc[D] - rd[C] + rc[C];
        pd[x] = static_cast<float>(((tl + br) - (tr + bl)) * inv_diag_area);
      }
    }
  }
}

/// Local standard deviations of one window size from the integral image `ii` and the integral of
/// squares `sq` (CV_64F) of the grey image padded by `pad` on every side.
void stdMap(const cv::Mat& ii, const cv::Mat& sq, int pad, int rows, int cols, int n, cv::Mat& out) {
  const int half = n / 2;
  const double inv_area = 1.0 / (static_cast<double>(n) * n);
  for (int y = 0; y < rows; ++y) {
    const int yp = y + pad;
    const double* sa = ii.ptr<double>(yp - half);
    const double* sb = ii.ptr<double>(yp + half + 1);
    const double* qa = sq.ptr<double>(yp - half);
    const double* qb = sq.ptr<double>(yp + half + 1);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const int A = x + pad - half, D = x + pad + half + 1;
      const double mean = (sb[D] - sa[D] - sb[A] + sa[A]) * inv_area;
      const double mean2 = (qb[D] - qa[D] - qb[A] + qa[A]) * inv_area;
      o[x] = static_cast<float>(std::sqrt(std::max(0.0, mean2 - mean * mean)));
    }
  }
}

}  // namespace

void computeVisualFeatures(const cv::Mat& bgr8, const VisualFeatureParams& params,
                           std::vector<cv::Mat>& out) {
  computeVisualFeatures(bgr8, params, allVisualFeatures(), out);
}

void computeVisualFeatures(const cv::Mat& bgr8, const VisualFeatureParams& params,
                           const VisualFeatureMask& enabled, std::vector<cv::Mat>& out) {
  require(!bgr8.empty(), "visual features: empty image");
  require(bgr8.type() == CV_8UC3, "visual features: image type must be CV_8UC3 (8-bit BGR), got " +
                                      cv::typeToString(bgr8.type()));
  params.validate();
  bool any_texture = false;
  for (int i = kFeatStd0; i <= kFeatStd2; ++i) any_texture = any_texture || enabled[i];
  if (params.smoothing > 1) {
    // The paper's features of the smoothed image, the texture of the image itself.
    cv::Mat smoothed;
    cv::blur(bgr8, smoothed, cv::Size(params.smoothing, params.smoothing), cv::Point(-1, -1),
             cv::BORDER_REPLICATE);
    VisualFeatureParams unsmoothed = params;
    unsmoothed.smoothing = 1;
    VisualFeatureMask paper = enabled, texture;
    texture.fill(false);
    std::vector<cv::Mat> t;  // with texture: shares out's texture buffers, reused below
    if (any_texture) t.resize(kNumVisualFeatures);
    for (int i = kFeatStd0; i <= kFeatStd2; ++i) {
      paper[i] = false;
      texture[i] = enabled[i];
      if (any_texture && out.size() > size_t(i)) t[i] = out[i];
    }
    computeVisualFeatures(smoothed, unsmoothed, paper, out);
    if (any_texture) {
      computeVisualFeatures(bgr8, unsmoothed, texture, t);
      for (int i = kFeatStd0; i <= kFeatStd2; ++i) out[i] = t[i];
    }
    return;
  }

  const int rows = bgr8.rows, cols = bgr8.cols;
  out.resize(kNumVisualFeatures);
  for (int i = 0; i < kNumVisualFeatures; ++i) {
    if (enabled[i])
      out[i].create(rows, cols, CV_32F);  // reuses the buffer when size and type already match
    else
      out[i].release();
  }

  bool any_colour = false, any_haar = false;
  for (int i = kFeatR; i <= kFeatV; ++i) any_colour = any_colour || enabled[i];
  for (int i = kFeatHaarV0; i <= kFeatHaarD2; ++i) any_haar = any_haar || enabled[i];

  // Colour channels straight from the 8-bit pixels (no float or HSV temporaries).
  if (any_colour) {
    constexpr float k255 = 1.0f / 255.0f;
    for (int y = 0; y < rows; ++y) {
      const uchar* src = bgr8.ptr<uchar>(y);
      float* pr = enabled[kFeatR] ? out[kFeatR].ptr<float>(y) : nullptr;
      float* pg = enabled[kFeatG] ? out[kFeatG].ptr<float>(y) : nullptr;
      float* pb = enabled[kFeatB] ? out[kFeatB].ptr<float>(y) : nullptr;
      float* ph = enabled[kFeatH] ? out[kFeatH].ptr<float>(y) : nullptr;
      float* ps = enabled[kFeatS] ? out[kFeatS].ptr<float>(y) : nullptr;
      float* pv = enabled[kFeatV] ? out[kFeatV].ptr<float>(y) : nullptr;
      for (int x = 0; x < cols; ++x) {
        const int b = src[3 * x], g = src[3 * x + 1], r = src[3 * x + 2];
        if (pr) pr[x] = static_cast<float>(r) * k255;
        if (pg) pg[x] = static_cast<float>(g) * k255;
        if (pb) pb[x] = static_cast<float>(b) * k255;
        if (ph || ps || pv) {
          // Hexcone HSV, as OpenCV's float COLOR_BGR2HSV: V = max, S = (max - min) / max,
          // H = 60 * (...) / (max - min) degrees, 0 for grey pixels; H scaled by 1/360.
          const int vmax = std::max(r, std::max(g, b));
          const int vmin = std::min(r, std::min(g, b));
          const int diff = vmax - vmin;
          if (pv) pv[x] = static_cast<float>(vmax) * k255;
          if (ps) ps[x] = vmax > 0 ? static_cast<float>(static_cast<double>(diff) / vmax) : 0.0f;
          if (ph) {
            double hue = 0.0;  // degrees
            if (diff > 0) {
              if (vmax == r)
                hue = 60.0 * (g - b) / diff;
              else if (vmax == g)
                hue = 120.0 + 60.0 * (b - r) / diff;
              else
                hue = 240.0 + 60.0 * (r - g) / diff;
              if (hue < 0.0) hue += 360.0;
            }
            float h01 = static_cast<float>(hue / 360.0);
            if (h01 >= 1.0f) h01 = 0.0f;  // float rounding of 359.99.. degrees wraps to red
            ph[x] = h01;
          }
        }
      }
    }
  }

  if (!any_haar && !any_texture) return;

  int pad = 0;
  for (int s = 0; s < 3; ++s) {
    const int base = kFeatHaarV0 + 3 * s;
    if (enabled[base] || enabled[base + 1] || enabled[base + 2] || enabled[kFeatStd0 + s])
      pad = std::max(pad, params.haar_sizes[s] / 2);
  }

  // Grey in [0, 1] (OpenCV's BGR2GRAY weights on BGR / 255), written straight into the padded
  // image; the border replicates the nearest image pixel (as cv::BORDER_REPLICATE).
  constexpr float kWr = 0.299f / 255.0f, kWg = 0.587f / 255.0f, kWb = 0.114f / 255.0f;
  cv::Mat padded(rows + 2 * pad, cols + 2 * pad, CV_32F);
  for (int y = 0; y < rows; ++y) {
    const uchar* src = bgr8.ptr<uchar>(y);
    float* dst = padded.ptr<float>(y + pad);
    for (int x = 0; x < cols; ++x)
      dst[x + pad] = kWb * src[3 * x] + kWg * src[3 * x + 1] + kWr * src[3 * x + 2];
    for (int k = 0; k < pad; ++k) {
      dst[k] = dst[pad];
      dst[pad + cols + k] = dst[pad + cols - 1];
    }
  }
  for (int k = 0; k < pad; ++k) {
    padded.row(pad).copyTo(padded.row(k));
    padded.row(pad + rows - 1).copyTo(padded.row(pad + rows + k));
  }
  cv::Mat ii, sq;
  if (any_texture)
    cv::integral(padded, ii, sq, CV_64F, CV_64F);
  else
    cv::integral(padded, ii, CV_64F);
  for (int s = 0; s < 3; ++s)
    if (enabled[kFeatStd0 + s]) stdMap(ii, sq, pad, rows, cols, params.haar_sizes[s], out[kFeatStd0 + s]);

  for (int s = 0; s < 3; ++s) {
    const int base = kFeatHaarV0 + 3 * s;
    cv::Mat* maps[3] = {nullptr, nullptr, nullptr};
    for (int k = 0; k < 3; ++k)
      if (enabled[base + k]) maps[k] = &out[base + k];
    if (maps[0] || maps[1] || maps[2])
      haarMaps(ii, pad, rows, cols, params.haar_sizes[s], maps[0], maps[1], maps[2]);
  }
}

}  // namespace terramap
