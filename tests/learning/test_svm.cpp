// Tests of terramap::SvmModel (libsvm wrapper with stored standardisation) and crossValidateSvm.
#include "terramap/learning/svm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"

namespace terramap {
namespace {

struct Data {
  std::vector<float> X;
  std::vector<int8_t> y;
  size_t size() const { return y.size(); }
};

/// Linearly separable 2D data: label +1 iff 2 x1 - x2 > 1, with a margin of 0.3 left empty.
/// Features are on very different scales (x1 ~ 1000 + u, x2 ~ 0.001 u) to exercise scaling.
Data separable(size_t n, uint32_t seed, bool positive_first) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  Data d;
  while (d.size() < n) {
    const float a = u(rng), b = u(rng);
    const float s = 2 * a - b - 1;
    if (std::abs(s) < 0.3f) continue;
    const int8_t label = s > 0 ? 1 : -1;
    if (d.y.empty() && (label > 0) != positive_first) continue;
    d.X.push_back(1000.f + a);
    d.X.push_back(0.001f * b);
    d.y.push_back(label);
  }
  return d;
}

/// XOR-like data: +1 in quadrants 1 and 3, -1 in 2 and 4, points kept away from the axes.
Data xorData(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.f, 2.f);
  Data d;
  while (d.size() < n) {
    const float a = u(rng), b = u(rng);
    if (std::abs(a) < 0.2f || std::abs(b) < 0.2f) continue;
    d.X.push_back(a);
    d.X.push_back(b);
    d.y.push_back(a * b > 0 ? 1 : -1);
  }
  return d;
}

double accuracy(const SvmModel& m, const Data& d) {
  size_t ok = 0;
  for (size_t k = 0; k < d.size(); ++k) ok += ((m.decision(&d.X[2 * k]) > 0) == (d.y[k] > 0));
  return double(ok) / double(d.size());
}

void expectSameDecisions(const SvmModel& a, const SvmModel& b, const Data& d) {
  for (size_t k = 0; k < d.size(); ++k) {
    const double x = a.decision(&d.X[2 * k]), y = b.decision(&d.X[2 * k]);
    EXPECT_NEAR(x, y, 1e-12 * std::max(1.0, std::abs(x))) << "row " << k;
  }
}

TEST(Svm, LinearSeparableHeldOutPerfect) {
  const Data train = separable(400, 1, true), test = separable(1000, 2, true);
  SvmModel m;
  EXPECT_FALSE(m.trained());
  const SvmTrainResult r = m.train(train.X, train.y, 2, SvmParams{});
  EXPECT_TRUE(m.trained());
  EXPECT_EQ(m.dims(), 2);
  EXPECT_EQ(r.samples, 400u);
  EXPECT_EQ(r.positives + r.negatives, 400u);
  EXPECT_GT(r.positives, 50u);
  EXPECT_GT(r.negatives, 50u);
  EXPECT_GE(r.support_vectors, 2u);
  EXPECT_DOUBLE_EQ(r.train_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(accuracy(m, test), 1.0);
  ASSERT_EQ(m.linearWeights().size(), 2u);
  // Standardised weights follow 2 x1 - x2: w1 > 0, w2 < 0.
  EXPECT_GT(m.linearWeights()[0], 0.0);
  EXPECT_LT(m.linearWeights()[1], 0.0);
  // The decision is w . x' + b with x' standardised: check against the stored weights' sign on
  // two clear points.
  const float pos[2] = {1000.f + 2.f, 0.001f * -2.f}, neg[2] = {1000.f - 2.f, 0.001f * 2.f};
  EXPECT_GT(m.decision(pos), 1.0);
  EXPECT_LT(m.decision(neg), -1.0);
}

TEST(Svm, SignConventionIndependentOfFirstClass) {
  const float pos[2] = {1000.f + 2.f, -0.002f}, neg[2] = {1000.f - 2.f, 0.002f};
  for (bool first : {true, false}) {
    const Data d = separable(300, 5, first);
    ASSERT_EQ(d.y[0] > 0, first);
    SvmModel m;
    m.train(d.X, d.y, 2, SvmParams{});
    EXPECT_GT(m.decision(pos), 0.0) << "positive first: " << first;
    EXPECT_LT(m.decision(neg), 0.0) << "positive first: " << first;
    EXPECT_DOUBLE_EQ(accuracy(m, d), 1.0);
    SvmParams rbf;
    rbf.kernel = SvmParams::Kernel::kRbf;
    rbf.C = 10;
    SvmModel r;
    r.train(d.X, d.y, 2, rbf);
    EXPECT_GT(r.decision(pos), 0.0) << "rbf, positive first: " << first;
    EXPECT_LT(r.decision(neg), 0.0) << "rbf, positive first: " << first;
  }
}

TEST(Svm, LinearRoundTripKeepsStandardisation) {
  const Data train = separable(300, 7, false), test = separable(500, 8, true);
  SvmParams p;
  p.C = 3.5;
  SvmModel m;
  m.train(train.X, train.y, 2, p);
  const std::string text = m.serialize();
  EXPECT_NE(text.find("scale_mean"), std::string::npos);
  EXPECT_NE(text.find("svm_weights"), std::string::npos);
  const SvmModel r = SvmModel::deserialize(text);
  EXPECT_EQ(r.dims(), 2);
  EXPECT_TRUE(r.trained());
  EXPECT_EQ(r.params().kernel, SvmParams::Kernel::kLinear);
  EXPECT_DOUBLE_EQ(r.params().C, 3.5);
  EXPECT_EQ(r.linearWeights(), m.linearWeights());
  EXPECT_EQ(r.bias(), m.bias());
  expectSameDecisions(m, r, test);
  // Without the stored scaling the decision on x1 ~ 1000 would be nonsense: the round-tripped
  // model still classifies the held-out set perfectly.
  EXPECT_DOUBLE_EQ(accuracy(r, test), 1.0);
  EXPECT_EQ(r.serialize(), text);
}

TEST(Svm, RbfLearnsXorAndRoundTrips) {
  const Data train = xorData(400, 11), test = xorData(1000, 12);
  SvmParams p;
  p.kernel = SvmParams::Kernel::kRbf;
  p.C = 10;
  p.gamma = 1.0;
  SvmModel m;
  const SvmTrainResult r = m.train(train.X, train.y, 2, p);
  EXPECT_TRUE(m.linearWeights().empty());
  EXPECT_GT(r.train_accuracy, 0.95);
  EXPECT_GT(accuracy(m, test), 0.95);
  const SvmModel back = SvmModel::deserialize(m.serialize());
  EXPECT_EQ(back.params().kernel, SvmParams::Kernel::kRbf);
  EXPECT_DOUBLE_EQ(back.params().gamma, 1.0);
  expectSameDecisions(m, back, test);
  // A linear SVM cannot learn XOR.
  SvmModel lin;
  lin.train(train.X, train.y, 2, SvmParams{});
  EXPECT_LT(accuracy(lin, test), 0.8);
}

TEST(Svm, RbfDefaultGammaIsOneOverDims) {
  const Data d = xorData(200, 13);
  SvmParams p;
  p.kernel = SvmParams::Kernel::kRbf;
  SvmModel m;
  m.train(d.X, d.y, 2, p);
  EXPECT_DOUBLE_EQ(m.params().gamma, 0.5);
  expectSameDecisions(m, SvmModel::deserialize(m.serialize()), d);
}

TEST(Svm, BadTrainingInputThrows) {
  const Data d = separable(50, 3, true);
  SvmModel m;
  // A single class.
  EXPECT_THROW(m.train(d.X, std::vector<int8_t>(d.size(), 1), 2, SvmParams{}), Error);
  EXPECT_THROW(m.train(d.X, std::vector<int8_t>(d.size(), -1), 2, SvmParams{}), Error);
  // No rows at all.
  EXPECT_THROW(m.train({}, {}, 2, SvmParams{}), Error);
  // NaN and infinity.
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    Data e = d;
    e.X[17] = bad;
    EXPECT_THROW(m.train(e.X, e.y, 2, SvmParams{}), Error);
  }
  // Mismatched sizes and dims.
  std::vector<float> X = d.X;
  X.pop_back();
  EXPECT_THROW(m.train(X, d.y, 2, SvmParams{}), Error);
  std::vector<int8_t> y = d.y;
  y.push_back(1);
  EXPECT_THROW(m.train(d.X, y, 2, SvmParams{}), Error);
  EXPECT_THROW(m.train(d.X, d.y, 3, SvmParams{}), Error);
  EXPECT_THROW(m.train(d.X, d.y, 0, SvmParams{}), Error);
  // Bad params.
  for (auto mut : std::vector<void (*)(SvmParams&)>{
           [](SvmParams& p) { p.C = 0; }, [](SvmParams& p) { p.C = -1; },
           [](SvmParams& p) { p.C = std::numeric_limits<double>::infinity(); },
           [](SvmParams& p) { p.gamma = -0.1; }, [](SvmParams& p) { p.eps = 0; },
           [](SvmParams& p) { p.cache_mb = 0; }}) {
    SvmParams p;
    mut(p);
    EXPECT_THROW(p.validate(), Error);
    EXPECT_THROW(m.train(d.X, d.y, 2, p), Error);
  }
  EXPECT_FALSE(m.trained());
}

TEST(Svm, DeserializeRejectsGarbageAndTruncation) {
  const Data d = separable(100, 4, true);
  SvmModel lin;
  lin.train(d.X, d.y, 2, SvmParams{});
  const std::string good = lin.serialize();
  SvmParams rp;
  rp.kernel = SvmParams::Kernel::kRbf;
  SvmModel rbf;
  rbf.train(d.X, d.y, 2, rp);
  const std::string good_rbf = rbf.serialize();
  ASSERT_NO_THROW(SvmModel::deserialize(good));
  ASSERT_NO_THROW(SvmModel::deserialize(good_rbf));

  std::vector<std::string> bad{
      "",
      "hello world",
      "\x01\x02\x03 garbage \xff",
      "svm_kernel poly\n",
      "svm_kernel linear\nsvm_C abc\n",
      "svm_dims -3\n",
      "svm_dims 0\n",
      "scale_mean 1 2\n",  // before svm_dims
      good.substr(0, good.find("svm_bias")),           // no bias, no weights
      good.substr(0, good.find("svm_weights")),        // no weights
      good.substr(0, good.rfind(' ')),                 // the last weight missing
      good_rbf.substr(0, good_rbf.size() * 3 / 4),     // truncated support vectors
      good + "extra_key 1\n",
  };
  // Zero or negative scale.
  {
    std::string s = good;
    const size_t at = s.find("scale_std ") + 10;
    s.replace(at, s.find(' ', at) - at, "0");
    bad.push_back(s);
  }
  for (const std::string& t : bad) EXPECT_THROW(SvmModel::deserialize(t), Error) << "input:\n" << t;
}

TEST(Svm, DeserializeHugeSupportVectorCountIsAnError) {
  // Regression (fixed): svm.cpp deserialize() resizes its vectors to a support-vector count read from the
  // file without a bound; a count beyond max_size() escapes as std::length_error instead of
  // terramap::Error (a smaller absurd count would try to allocate it).
  const std::string text =
      "svm_kernel rbf\nsvm_C 1\nsvm_gamma 1\nsvm_dims 2\nscale_mean 0 0\nscale_std 1 1\n"
      "svm_bias 0\nsvm_support_vectors 18446744073709551615\n1 2 3\n";
  EXPECT_THROW(SvmModel::deserialize(text), Error);
}

/// The one-line message of the terramap::Error `fn` throws ("" and a failure when none).
template <typename Fn>
std::string svmError(Fn fn) {
  try {
    fn();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "no terramap::Error thrown";
  return {};
}

std::string replaceValue(const std::string& text, const std::string& key, const std::string& value) {
  const size_t at = text.find(key + " ");
  EXPECT_NE(at, std::string::npos) << key;
  const size_t b = at + key.size() + 1, e = text.find('\n', b);
  return text.substr(0, b) + value + text.substr(e);
}

TEST(SvmHostile, DeclaredSupportVectorCountIsCheckedBeforeAllocating) {
  // Found by fuzzing: "svm_support_vectors 3128891" over a few lines allocated 3e6 rows first.
  const std::string text =
      "svm_kernel rbf\nsvm_C 10\nsvm_gamma 0.5\nsvm_dims 3\nscale_mean 0 0 0\nscale_std 1 1 1\n"
      "svm_bias 0.1\nsvm_support_vectors 3128891\n0.5 1 2 3\n";
  try {
    SvmModel::deserialize(text);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("svm_support_vectors says 3128891 rows"), std::string::npos) << e.what();
  }
}

TEST(SvmHostile, TruncatedBlockNeedsItsFinalNewline) {
  // Was: a block cut inside its last weight (-0.77 of -0.77115678...) read with the changed value.
  const Data d = separable(100, 4, true);
  SvmModel lin;
  lin.train(d.X, d.y, 2, SvmParams{});
  const std::string good = lin.serialize();
  ASSERT_EQ(good.back(), '\n');
  ASSERT_NO_THROW(SvmModel::deserialize(good));
  for (size_t cut : {size_t(1), size_t(3), size_t(8)}) {
    const std::string msg = svmError([&] { SvmModel::deserialize(good.substr(0, good.size() - cut)); });
    EXPECT_NE(msg.find("does not end with a newline"), std::string::npos) << msg;
  }
  SvmParams rp;
  rp.kernel = SvmParams::Kernel::kRbf;
  SvmModel rbf;
  rbf.train(d.X, d.y, 2, rp);
  const std::string good_rbf = rbf.serialize();
  ASSERT_NO_THROW(SvmModel::deserialize(good_rbf));
  EXPECT_NE(svmError([&] { SvmModel::deserialize(good_rbf.substr(0, good_rbf.size() - 4)); }).find("newline"),
            std::string::npos);
  // Cut after a whole line inside the support vectors: the count says more.
  const size_t cut = good_rbf.rfind('\n', good_rbf.size() - 2) + 1;
  EXPECT_NE(svmError([&] { SvmModel::deserialize(good_rbf.substr(0, cut)); }).find("truncated support vectors"),
            std::string::npos);
}

TEST(SvmHostile, DuplicateUnknownAndMalformedKeysNameTheKey) {
  const Data d = separable(100, 4, true);
  SvmModel lin;
  lin.train(d.X, d.y, 2, SvmParams{});
  const std::string good = lin.serialize();
  const auto expectMsg = [](const std::string& text, const std::string& needle) {
    const std::string msg = svmError([&] { SvmModel::deserialize(text); });
    EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n expected: " << needle << "\n input:\n" << text;
  };
  expectMsg(good + "svm_C 5\n", "duplicate key 'svm_C'");               // was: the second value silently won
  expectMsg(good + "scale_std 1 1\n", "duplicate key 'scale_std'");
  expectMsg(replaceValue(good, "svm_C", "0x64"), "bad value for 'svm_C': '0x64'");  // hex
  expectMsg(replaceValue(good, "svm_C", "inf"), "bad value for 'svm_C': 'inf'");
  expectMsg(replaceValue(good, "svm_C", "100abc"), "bad value for 'svm_C': '100abc'");  // was: read as 100
  expectMsg(replaceValue(good, "svm_bias", "1e999"), "bad value for 'svm_bias': '1e999'");
  expectMsg(replaceValue(good, "svm_bias", "nan"), "bad value for 'svm_bias': 'nan'");
  expectMsg(replaceValue(good, "svm_C", "1 2"), "'svm_C' needs 1 value, got 2");
  expectMsg(replaceValue(good, "svm_dims", "2.0"), "bad value for 'svm_dims': '2.0'");
  expectMsg(replaceValue(good, "scale_mean", "1 2 3"), "scale_mean has 3 values, svm_dims is 2");
  expectMsg(replaceValue(good, "svm_weights", "1"), "svm_weights has 1 values, svm_dims is 2");
  expectMsg(replaceValue(good, "svm_weights", "1 nan"), "bad value for 'svm_weights': 'nan'");
  expectMsg(good + "svm_wieghts 1 2\n", "unknown key 'svm_wieghts'");
}

TEST(SvmHostile, ModelValuesAreValidatedOnLoad) {
  // Was: svm_gamma -1 (or 0, or svm_C 0) loaded and used.
  const Data d = xorData(200, 13);
  SvmParams rp;
  rp.kernel = SvmParams::Kernel::kRbf;
  SvmModel rbf;
  rbf.train(d.X, d.y, 2, rp);
  const std::string good = rbf.serialize();
  const auto expectMsg = [](const std::string& text, const std::string& needle) {
    const std::string msg = svmError([&] { SvmModel::deserialize(text); });
    EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n expected: " << needle;
  };
  expectMsg(replaceValue(good, "svm_gamma", "-1"), "svm_gamma must be > 0");
  expectMsg(replaceValue(good, "svm_gamma", "0"), "svm_gamma must be > 0");
  expectMsg(replaceValue(good, "svm_C", "0"), "svm_C must be > 0");
  expectMsg(replaceValue(good, "svm_C", "-3"), "svm_C must be > 0");
  expectMsg(replaceValue(good, "scale_std", "1 -1"), "scale_std values must be > 0");
  expectMsg(replaceValue(good, "svm_kernel", "linear"), "a linear model needs svm_weights");
  expectMsg(replaceValue(good, "svm_support_vectors", "0"), "bad value for 'svm_support_vectors': '0'");
  // A support vector row with a value missing, or a bad number in it.
  const size_t row = good.find('\n', good.find("svm_support_vectors")) + 1;
  const size_t row_end = good.find('\n', row);
  const std::string first = good.substr(row, row_end - row);
  expectMsg(good.substr(0, row) + first.substr(0, first.rfind(' ')) + good.substr(row_end), "support vector 1 has 2 values");
  expectMsg(good.substr(0, row) + first.substr(0, first.rfind(' ')) + " 1e40" + good.substr(row_end),
            "support vector value out of float range");
  expectMsg(good.substr(0, row) + first.substr(0, first.rfind(' ')) + " 0x1" + good.substr(row_end),
            "bad support vector value '0x1'");
  // Every key is needed.
  for (const char* key : {"svm_kernel ", "svm_C ", "svm_gamma ", "svm_bias "}) {
    const size_t at = good.find(key);
    const std::string cut = good.substr(0, at) + good.substr(good.find('\n', at) + 1);
    expectMsg(cut, "incomplete (no '");
  }
}

TEST(SvmHostile, ControlBytesInKeysStayOneCleanLine) {
  const std::string msg = svmError([] { SvmModel::deserialize("svm_\x01kernel rbf\n"); });
  for (unsigned char c : msg) EXPECT_FALSE(c < 0x20 || c == 0x7f) << msg;
  EXPECT_NE(msg.find("unknown key 'svm_\\x01kernel'"), std::string::npos) << msg;
}

TEST(Svm, CrossValidation) {
  const Data d = separable(300, 21, true);
  const double acc = crossValidateSvm(d.X, d.y, 2, SvmParams{}, 5);
  EXPECT_GE(acc, 0.99);
  EXPECT_LE(acc, 1.0);
  // Same seed, same answer.
  EXPECT_EQ(crossValidateSvm(d.X, d.y, 2, SvmParams{}, 5), acc);
  // Pure noise: a value in [0, 1] (about 0.5).
  std::mt19937 rng(5);
  Data noise;
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int k = 0; k < 200; ++k) {
    noise.X.push_back(u(rng));
    noise.X.push_back(u(rng));
    noise.y.push_back(k % 2 ? 1 : -1);
  }
  const double na = crossValidateSvm(noise.X, noise.y, 2, SvmParams{}, 4);
  EXPECT_GE(na, 0.0);
  EXPECT_LE(na, 0.8);
  EXPECT_THROW(crossValidateSvm(d.X, d.y, 2, SvmParams{}, 1), Error);
  EXPECT_THROW(crossValidateSvm(d.X, d.y, 2, SvmParams{}, 301), Error);
  EXPECT_THROW(crossValidateSvm(d.X, std::vector<int8_t>(d.size(), 1), 2, SvmParams{}, 5), Error);
}

TEST(Standardizer, MeanAndPopulationStd) {
  Standardizer s;
  // Two features over three rows: (1, 5), (2, 5), (3, 5).
  s.fit({1.f, 5.f, 2.f, 5.f, 3.f, 5.f}, 2);
  ASSERT_EQ(s.dims(), 2);
  EXPECT_DOUBLE_EQ(s.mean[0], 2.0);
  EXPECT_DOUBLE_EQ(s.mean[1], 5.0);
  EXPECT_DOUBLE_EQ(s.scale[0], std::sqrt(2.0 / 3.0));
  EXPECT_DOUBLE_EQ(s.scale[1], 1.0);  // constant feature stays unscaled
}

}  // namespace
}  // namespace terramap

namespace terramap {
namespace {

TEST(Svm, LibsvmPredictionMatchesOwnDecision) {
  const Data train = xorData(300, 21), test = xorData(500, 22);
  for (const auto kernel : {SvmParams::Kernel::kRbf, SvmParams::Kernel::kLinear}) {
    SvmParams p;
    p.kernel = kernel;
    p.C = 10;
    p.gamma = 0.5;
    SvmModel m;
    m.train(train.X, train.y, 2, p);
    std::vector<double> lib(test.size());
    m.decisionsLibsvm(test.X.data(), test.size(), lib.data());
    for (size_t k = 0; k < test.size(); ++k)
      EXPECT_NEAR(lib[k], m.decision(&test.X[2 * k]), 1e-9) << "row " << k;
    if (kernel == SvmParams::Kernel::kRbf) {
      EXPECT_GT(m.supportVectors().size(), 0u);
      EXPECT_EQ(m.supportVectors().size(), m.coefficients().size());
      EXPECT_EQ(m.standardizer().dims(), 2);
    }
  }
  EXPECT_THROW(SvmModel().decisionsLibsvm(test.X.data(), 1, nullptr), Error);
}

}  // namespace
}  // namespace terramap
