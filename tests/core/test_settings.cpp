// The settings description (terramap/core/settings.hpp): parsing, ranges, formats and the
// builders, on a Params struct of every kind.
#include "terramap/core/settings.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

using testing::errorOf;

enum class Mode { kA, kB };

struct Inner {
  double cell = 0.5;
};

struct Toy {
  Inner inner;
  int levels = 4;
  bool flag = false;
  Mode mode = Mode::kA;
  double off_or = 0;
  std::vector<double> origin{0, 0, 0};
  std::vector<std::string> names{"f1", "f2"};

  static const Settings<Toy>& settings() {
    using setting::number;
    static const Settings<Toy> t = {
        number<Toy>("cell", [](auto& p) -> auto& { return p.inner.cell; }, "m", range::leftOpen(0.01, 100), "cell edge"),
        number<Toy>("levels", [](auto& p) -> auto& { return p.levels; }, "", range::closed(1, 50), "levels"),
        setting::boolean<Toy>("flag", [](auto& p) -> auto& { return p.flag; }, "a switch"),
        setting::choice<Toy>("mode", [](auto& p) -> auto& { return p.mode; },
                             std::vector<std::pair<std::string, Mode>>{{"a", Mode::kA}, {"b", Mode::kB}}, "the mode"),
        number<Toy>("off_or", [](auto& p) -> auto& { return p.off_or; }, "m", range::closed(1, 500).orOff(0), "0 = off"),
        setting::custom<Toy>({"origin", SettingType::kReals, "m", range::any(), {}, 3, "a point"},
                             [](const Toy& p) -> SettingValue { return p.origin; },
                             [](Toy& p, const SettingValue& v) { p.origin = std::get<std::vector<double>>(v); }),
        setting::custom<Toy>({"names", SettingType::kNames, "", range::any(), {"f1", "f2", "f3"}, 0, "names"},
                             [](const Toy& p) -> SettingValue { return p.names; },
                             [](Toy& p, const SettingValue& v) { p.names = std::get<std::vector<std::string>>(v); }),
    };
    return t;
  }
};

const SettingInfo& info(const char* key) { return *findSetting(Toy::settings(), key); }

TEST(Settings, RoundTripOfEveryKindThroughBothTextForms) {
  Toy p;
  p.inner.cell = 0.1;
  p.levels = 7;
  p.flag = true;
  p.mode = Mode::kB;
  p.off_or = 12.5;
  p.origin = {1.5, -2, 1e-3};
  p.names = {"f3", "f1"};
  Toy q;
  for (const auto& s : Toy::settings()) {
    const std::string model_form = formatSetting(s, s.get(p));
    std::vector<std::string> tokens;
    for (size_t b = 0, e; b <= model_form.size(); b = e + 1) {
      e = std::min(model_form.find(' ', b), model_form.size());
      tokens.push_back(model_form.substr(b, e - b));
    }
    s.set(q, parseSettingTokens(s, tokens));
    EXPECT_EQ(s.get(q), s.get(p)) << s.key << ": " << model_form;
    Toy r;
    s.set(r, parseSettingFlag(s, formatSetting(s, s.get(p), 17, ',')));
    EXPECT_EQ(s.get(r), s.get(p)) << s.key;
  }
  EXPECT_EQ(q.inner.cell, 0.1);  // a nested field, written through the one accessor
  EXPECT_EQ(q.mode, Mode::kB);
  EXPECT_EQ(formatSetting(info("cell"), 0.1), "0.10000000000000001");  // exact by default
  EXPECT_EQ(formatSetting(info("flag"), true), "1");
  EXPECT_EQ(formatSetting(info("origin"), std::vector<double>{1, 2, 3}, 6, ','), "1,2,3");
}

TEST(Settings, RangesAndStrictNumbersAreRefusedWithTheKeyAndTheValue) {
  const auto tokErr = [](const char* key, std::vector<std::string> t) {
    return errorOf([&] { parseSettingTokens(info(key), t); });
  };
  EXPECT_EQ(tokErr("cell", {"0.01"}), "cell must be in (0.01, 100] m, got 0.01");
  EXPECT_EQ(tokErr("cell", {"100"}), "");
  EXPECT_EQ(tokErr("cell", {"0.5x"}), "bad value for 'cell': '0.5x'");
  EXPECT_EQ(tokErr("cell", {"inf"}), "bad value for 'cell': 'inf'");
  EXPECT_EQ(tokErr("cell", {"1", "2"}), "'cell' needs 1 value, got 2");
  EXPECT_EQ(tokErr("levels", {"4.5"}), "levels must be an integer in [1, 50], got '4.5'");
  EXPECT_EQ(tokErr("levels", {"51"}), "levels must be an integer in [1, 50], got '51'");
  EXPECT_EQ(tokErr("flag", {"2"}), "flag must be 0 or 1, got '2'");
  EXPECT_EQ(tokErr("flag", {"true"}), "flag must be 0 or 1, got 'true'");  // model files: 0 / 1 only
  EXPECT_EQ(tokErr("mode", {"c"}), "mode must be a or b, got 'c'");
  EXPECT_EQ(tokErr("off_or", {"0"}), "");
  EXPECT_EQ(tokErr("off_or", {"0.5"}), "off_or must be 0 or in [1, 500] m, got 0.5");
  EXPECT_EQ(tokErr("origin", {"1", "2"}), "'origin' needs 3 values, got 2");
  EXPECT_EQ(tokErr("names", {"f1", "f1"}), "names: 'f1' listed twice");
  EXPECT_EQ(tokErr("names", {"f9"}), "names: unknown name 'f9' (f1, f2, f3)");
  EXPECT_EQ(tokErr("names", {}), "'names' needs at least one name");
  // Flags: named as typed, commas for lists, on / off for switches.
  EXPECT_EQ(errorOf([] { parseSettingFlag(info("cell"), "200"); }), "--cell must be in (0.01, 100] m, got 200");
  EXPECT_EQ(errorOf([] { parseSettingFlag(info("origin"), "1,2,"); }), "'--origin' has an empty item: '1,2,'");
  EXPECT_EQ(std::get<bool>(parseSettingFlag(info("flag"), "on")), true);
  EXPECT_EQ(std::get<bool>(parseSettingFlag(info("flag"), "off")), false);
  EXPECT_NE(errorOf([] { parseSettingFlag(info("flag"), "yes"); }), "");
  // checkSettings: what a struct holds, whoever set it (validate()).
  Toy p;
  EXPECT_NO_THROW(checkSettings(Toy::settings(), p));
  p.inner.cell = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(errorOf([&] { checkSettings(Toy::settings(), p); }), "cell must be in (0.01, 100] m, got nan");
  p = Toy{};
  p.origin = {1, 2};
  EXPECT_EQ(errorOf([&] { checkSettings(Toy::settings(), p); }), "'origin' needs 3 values, got 2");
}

TEST(Settings, DescriptionsForHelp) {
  EXPECT_EQ(info("cell").flag(), "cell");
  EXPECT_EQ(info("off_or").flag(), "off-or");
  EXPECT_EQ(info("cell").describe(), "cell edge (m, (0.01, 100])");
  EXPECT_EQ(info("levels").describe(), "levels ([1, 50])");
  EXPECT_EQ(info("off_or").describe(), "0 = off (m, 0 or [1, 500])");
  EXPECT_EQ(info("names").describe(), "names (of f1,f2,f3)");
  EXPECT_EQ(info("mode").metavar(), "a|b");
  EXPECT_EQ(info("origin").metavar(), "X,Y,Z");
  EXPECT_EQ(range::above(0).text(), "> 0");
  EXPECT_EQ(range::atLeast(0).text(), ">= 0");
  EXPECT_EQ(range::any().text(), "finite");
  EXPECT_EQ(range::open(0, 90).text(), "(0, 90)");
  EXPECT_FALSE(range::above(0).contains(0));
  EXPECT_TRUE(range::closed(1, 2).orOff(0).contains(0));
  EXPECT_FALSE(range::any().contains(std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace terramap
