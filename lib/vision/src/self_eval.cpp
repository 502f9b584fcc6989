#include "terramap/vision/self_eval.hpp"
#include "terramap/vision/online_parts_settings.hpp"

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<SelfEvalParams>& selfEvalSettings() {
  using P = SelfEvalParams;
  static const Settings<P> t = [] {
    const auto& d = selfEvalSettingInfo();
    return Settings<P>{
        setting::bound<P>(d, "boundary_px", [](auto& p) -> auto& { return p.boundary_px; }),
        setting::bound<P>(d, "candidate_step", [](auto& p) -> auto& { return p.candidate_step; }),
        setting::boundChoice<P>(d, "candidates", [](auto& p) -> auto& { return p.island_candidates; },
                                std::vector<std::pair<std::string, bool>>{{"holes", false}, {"both", true}}),
    };
  }();
  return t;
}

void SelfEvalParams::validate() const {
  morphology.validate();
  checkSettings(selfEvalSettings(), *this);  // each setting's range, from its description
}

SelfEvalResult selfEvaluate(const cv::Mat& decision, const SelfEvalParams& params, cv::Mat& morph,
                            const std::vector<cv::Point>& support) {
  params.validate();
  require(!decision.empty() && decision.type() == CV_32F, "self-evaluation needs a CV_32F decision map");
  Timer timer;
  SelfEvalResult r;
  // The classification compared with the morphology: the (smoothed) decision > 0, the same
  // map the morphology starts from, so that a disagreement is the morphology's doing alone.
  cv::Mat smooth;
  const int s = params.morphology.decision_smoothing;
  if (s > 1)
    cv::blur(decision, smooth, cv::Size(s, s), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  else
    smooth = decision;
  MaskRefineParams mp = params.morphology;
  mp.decision_smoothing = 1;
  r.morphology = refineGroundMask(smooth, mp, morph, support);

  // Eq. (20): V(r, c) = 1 where classification and morphology disagree; (17)-(19) by region.
  const int rows = decision.rows, cols = decision.cols;
  for (int y = 0; y < rows; ++y) {
    const float* d = smooth.ptr<float>(y);
    const uint8_t* m = morph.ptr<uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      const bool c = d[x] > 0.f, g = m[x] != 0;
      if (g) {
        ++r.ground_region;
        r.filled += !c;
      } else {
        ++r.non_ground_region;
        r.removed += c;
      }
    }
  }
  r.eafp = r.ground_region ? double(r.filled) / double(r.ground_region) : 0.0;                 // (17)
  r.eafn = r.non_ground_region ? double(r.removed) / double(r.non_ground_region) : 0.0;        // (18)
  r.eaf = double(r.filled + r.removed) / double(std::max<size_t>(1, decision.total()));        // (19)

  // §7.2 item 3: candidates farther than boundary_px from the morphological boundary (both
  // regions eroded by a (2b+1) square: Chebyshev distance), sampled on a grid.
  if (r.filled + r.removed > 0) {
    // Eroded into their own buffers: `inner_g = morph` would share morph's pixels, and erode()
    // would then write the eroded region into the frame's mask itself (every online frame's
    // ground region shrank by boundary_px around its boundary before issue 21).
    cv::Mat inner_g, inner_n = morph == 0;
    if (params.boundary_px > 0) {
      const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * params.boundary_px + 1, 2 * params.boundary_px + 1));
      cv::erode(morph, inner_g, k);
      cv::Mat n = inner_n;
      inner_n = cv::Mat();
      cv::erode(n, inner_n, k);
    } else {
      inner_g = morph;
    }
    const int step = params.candidate_step;
    for (int y = step / 2; y < rows; y += step) {
      const float* d = smooth.ptr<float>(y);
      const float* raw = decision.ptr<float>(y);
      const uint8_t* m = morph.ptr<uint8_t>(y);
      const uint8_t* ig = inner_g.ptr<uint8_t>(y);
      const uint8_t* in = inner_n.ptr<uint8_t>(y);
      for (int x = step / 2; x < cols; x += step) {
        const bool c = d[x] > 0.f, g = m[x] != 0;
        if (c == g) continue;
        if (g ? !ig[x] : !in[x]) continue;
        if (!g && !params.island_candidates) continue;
        r.candidates.push_back({x, y, int8_t(g ? 1 : -1), raw[x]});
      }
    }
  }
  r.status = Status::kOk;
  r.ms = timer.ms();
  return r;
}

}  // namespace terramap
