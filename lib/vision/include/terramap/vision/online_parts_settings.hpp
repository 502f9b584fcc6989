#pragma once
// The settings of the parts of online learning in lib/vision: the self-evaluation
// (SelfEvalParams, self_eval.hpp; Zhou et al. 2012 sec. 7.1-7.2) and the bounded training database
// (TrainingDatabaseParams, training_database.hpp; sec. 7.2), described once and without OpenCV
// (header-only: the executable's flag table of `terramap online` and OnlineParams' table read
// them). selfEvalSettings() and trainingDatabaseSettings() bind them; each validate() reads them.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

inline const std::vector<SettingInfo>& selfEvalSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("boundary_px", T::kInt, "px", range::closed(0, 1000),
           "no retraining candidates nearer than this to the morphological boundary (paper 20)", "20"),
      info("candidate_step", T::kInt, "px", range::closed(1, 64), "retraining candidates on a grid of this step", "4"),
      info("candidates", T::kChoice, "", range::any(),
           "retraining candidates: holes (the filled holes, as ground) or both (also the removed ground regions, as "
           "non-ground: the paper's sec. 7.1.2)",
           "both", {"holes", "both"}),
  };
  return t;
}

inline const std::vector<SettingInfo>& trainingDatabaseSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("capacity", T::kInt, "", range::closed(50, 1000000), "training database rows at most (sec. 7.2)", "3000"),
      info("max_new", T::kInt, "", range::closed(1, 1000000), "new rows one update adds at most (at most capacity)",
           "600"),
      info("balance_classes", T::kBool, "", range::any(), "a reset keeps an equal number of each class", "off"),
  };
  return t;
}

}  // namespace terramap
